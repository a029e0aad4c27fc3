"""The review tools on the README's CartPole policy, and the proven passes' differential test.

Runs, on ``tests/data/quick_cartpole.policy.json``: ``verify`` of a true and a false
property (the counterexample confirmed by the interpreter, the emitted Python and C), the
noise curve over σ (100 test episodes each) and the 10⁴-step horizon (10 episodes); then
the proven passes against the original on random programs with hostile constants and
adversarial inputs (``tests/passes/hostile.py``), counting any decision that differs;
and the proofs' time: ``verify`` on seeded random oblique MountainCar policies (the time
of each query, its verdict, the share ``unknown``), plus the exact LP against sympy's
``linprog`` on the same degenerate systems (how often sympy's answer is wrong or late).

``--proofs LABEL`` runs only the proof timing and stores it under ``proofs.LABEL`` of the
results file; ``PYTHONPATH=<an older checkout> python benchmarks/review.py --proofs before``
measures the code before a change on the same queries (an over-long query is stopped after
``--cap`` seconds and counted as a hang).

Results: ``runs/benchmarks/results/review.json`` (``benchmarks/results/`` with ``--write``).
"""

from __future__ import annotations

import argparse
import inspect
import random
import signal
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.append(str(ROOT))  # tests.passes.hostile; a PYTHONPATH checkout's dtcc comes first

from results_io import add_write_flag, command, provenance, read_results, save  # noqa: E402

from dtcc.ir.parse import parse  # noqa: E402
from dtcc.ir.program import Outputs, Program  # noqa: E402
from dtcc.ir.walk import leaves  # noqa: E402
from dtcc.policy import LeafStats, Policy, load  # noqa: E402
from dtcc.review import verify  # noqa: E402
from dtcc.tasks import get_task  # noqa: E402
from tests.passes.hostile import adversarial, decision, proven, random_tree  # noqa: E402

POLICY = ROOT / "tests" / "data" / "quick_cartpole.policy.json"
SIGMAS = (0.0, 0.01, 0.02, 0.05, 0.1, 0.2)


def _verify() -> dict[str, Any]:
    policy = load(POLICY)
    true = verify(policy, ["theta > 0.1", "omega > -0.3"], "action == push_right")
    false = verify(policy, ["theta > 0.1"], "action == push_right")
    return {"true_property": true.to_json(), "false_property": false.to_json()}


def _robustness() -> dict[str, Any]:
    from dtcc.review.robustness import horizon, noise_curve
    from dtcc.rl.scoring import policy_task

    policy = load(POLICY)
    task = policy_task(policy)
    points = noise_curve(policy, task, SIGMAS, 100, 0)
    long = horizon(policy, task, 10_000, 10, 0)
    return {"noise": [p.to_json() for p in points], "horizon": long.to_json()}


def _differential(programs: int, inputs: int) -> dict[str, Any]:
    rng = np.random.default_rng(2026)
    boxes = [get_task(t).enforced for t in ("CartPole-v1", "MountainCar-v0", "LunarLander-v3")]
    checked = differ = changed = 0
    for number in range(programs):
        box = boxes[number % len(boxes)]
        tree = random_tree(rng, len(box), int(rng.integers(1, 7)), regression=number % 4 == 0)
        simple = proven(tree, box)
        changed += simple != tree
        for obs in adversarial(tree, len(box), box, rng, inputs):
            checked += 1
            differ += decision(simple, obs) != decision(tree, obs)
    return {"programs": programs, "inputs_per_program": inputs, "inputs": checked,
            "programs_simplified": changed, "decisions_changed": differ}


NAMES = ("position", "velocity")


class _Late(Exception):
    """A query ran past the benchmark's cap (the code under test has no time limit)."""


@contextmanager
def _cap(seconds: float) -> Iterator[None]:
    def stop(signum: int, frame: object) -> None:
        raise _Late

    old = signal.signal(signal.SIGALRM, stop)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _oblique(rng: random.Random) -> str:
    """A test as the thesis' oblique grammars write them (a bare one three times in ten)."""
    a, b = NAMES if rng.random() < 0.5 else NAMES[::-1]

    def c() -> float:
        return round(rng.uniform(-1.2, 1.2), rng.choice([1, 2, 3, 4]))

    roll = rng.random()
    if roll < 0.3:
        return f"{a} {rng.choice(['<', '<=', '>', '>='])} {c()}"
    if roll < 0.6:
        return f"({a} + ({c()} * {b})) {rng.choice(['<', '<='])} (({c()} * {a}) - {abs(c())})"
    return f"({c()} * {a} + {c()} * {b}) {rng.choice(['<', '>'])} {c()}"


def _tree_text(rng: random.Random, depth: int) -> str:
    if depth == 0 or rng.random() < 0.25:
        return f"action({rng.randint(0, 2)})"
    return (f"if {_oblique(rng)} then {_tree_text(rng, depth - 1)} "
            f"else {_tree_text(rng, depth - 1)}")


def _queries(count: int) -> Iterator[tuple[Policy, list[str], str]]:
    """Seeded random oblique MountainCar policies, two queries each."""
    rng = random.Random(28)
    task = get_task("MountainCar-v0")
    for _ in range(count // 2):
        tree = parse(_tree_text(rng, rng.randint(2, 5)), task.signature)
        program = Program(task.inputs, tree, Outputs("discrete", task.actions),
                          task_id=task.id)
        policy = Policy(program, {leaf.id: LeafStats(action=leaf.output.k)  # type: ignore
                                  for leaf in leaves(tree)})
        for _ in range(2):
            assume = [_oblique(rng) for _ in range(rng.randint(1, 3))]
            yield policy, assume, f"action == {rng.randint(0, 2)}"


def _percentiles(values: list[float]) -> dict[str, float]:
    ordered = np.sort(np.asarray(values))
    return {f"p{q}": round(float(np.percentile(ordered, q)), 4) for q in (50, 90, 99)} | {
        "max": round(float(ordered[-1]), 4), "mean": round(float(ordered.mean()), 4)}


def _proof_times(count: int, cap: float) -> dict[str, Any]:
    """Each query's time and verdict; an over-cap query is a hang (and unknown)."""
    bounded = "timeout" in inspect.signature(verify).parameters
    times: list[float] = []
    verdicts = {"holds": 0, "fails": 0, "unknown": 0, "hang": 0}
    timed_out = 0
    for policy, assume, expect in _queries(count):
        start = time.perf_counter()
        try:
            with _cap(cap):
                result = verify(policy, assume, expect, search=200, confirm=False)
        except _Late:
            verdicts["hang"] += 1
            times.append(cap)
            continue
        times.append(time.perf_counter() - start)
        verdicts[result.verdict] += 1
        timed_out += getattr(result, "timed_out", 0)
    unknown = verdicts["unknown"] + verdicts["hang"]
    return {"queries": len(times), "time_limit_per_path": bounded, "verdicts": verdicts,
            "unknown_share": round(unknown / len(times), 4), "paths_timed_out": timed_out,
            "seconds_per_query": _percentiles(times), "total_seconds": round(sum(times), 1)}


def _degenerate(rng: random.Random) -> tuple[list[list[Fraction]], list[Fraction]]:
    """10 strict rows through one vertex (mostly) over 3 variables: the hard LPs."""
    def num() -> Fraction:
        if rng.random() < 0.5:
            return Fraction(rng.choice([-3, -2, -1, 0, 1, 2, 3]))
        return Fraction(round(rng.uniform(-1.5, 1.5), rng.choice([1, 2, 3])))

    vertex = [num() for _ in range(3)]
    rows, limits = [], []
    for _ in range(rng.randint(8, 12)):
        a = [num() for _ in range(3)]
        rows.append(a)
        limits.append(sum((x * y for x, y in zip(a, vertex, strict=True)), Fraction(0))
                      + (Fraction(0) if rng.random() < 0.7 else num()))
    return rows, limits


def _sympy_answer(rows: list[list[Fraction]], limits: list[Fraction],
                  cap: float) -> tuple[str, list[Fraction] | None]:
    """sympy's ``linprog`` on ``max t`` s.t. ``a·x + t <= b``, ``t <= 1`` (the old form)."""
    from sympy.solvers.simplex import InfeasibleLPError, linprog

    upper = [[*a, *(-v for v in a), Fraction(1), Fraction(-1)] for a in rows]
    upper.append([Fraction(0)] * 6 + [Fraction(1), Fraction(-1)])
    try:
        with _cap(cap):
            optimum, point = linprog([Fraction(0)] * 6 + [Fraction(-1), Fraction(1)], upper,
                                     [*limits, Fraction(1)])
    except InfeasibleLPError:
        return "infeasible", None
    except _Late:
        return "hang", None
    x = [Fraction(point[j]) - Fraction(point[3 + j]) for j in range(3)]
    return ("feasible" if -optimum > 0 else "infeasible"), x


def _against_sympy(count: int, cap: float) -> dict[str, Any]:
    """The exact LP and sympy on the same systems: agreement, sympy's failures, times."""
    from dtcc.passes.exact_lp import Deadline, Feasible, Row, solve

    rng = random.Random(2028)
    counts = {"systems": 0, "sympy_hang": 0, "sympy_wrong": 0, "sympy_point_breaks_rows": 0}
    mine_times: list[float] = []
    theirs_times: list[float] = []
    for _ in range(count):
        rows, limits = _degenerate(rng)
        system = [Row(tuple(a), "<", b) for a, b in zip(rows, limits, strict=True)]
        start = time.perf_counter()
        truth = isinstance(solve(system, 3, Deadline(30.0)), Feasible)
        mine_times.append(time.perf_counter() - start)
        start = time.perf_counter()
        said, point = _sympy_answer(rows, limits, cap)
        theirs_times.append(time.perf_counter() - start)
        counts["systems"] += 1
        counts["sympy_hang"] += said == "hang"
        counts["sympy_wrong"] += said != "hang" and (said == "feasible") != truth
        counts["sympy_point_breaks_rows"] += point is not None and said == "feasible" and any(
            sum((a * v for a, v in zip(r, point, strict=True)), Fraction(0)) >= b
            for r, b in zip(rows, limits, strict=True))
    return {**counts, "sympy_cap_seconds": cap, "exact_seconds": _percentiles(mine_times),
            "sympy_seconds": _percentiles(theirs_times)}


def _proofs(label: str, queries: int, systems: int, cap: float) -> dict[str, Any]:
    found: dict[str, Any] = {label: {**_proof_times(queries, cap), "command": command(),
                                     "provenance": provenance()}}
    try:
        found["exact_vs_sympy"] = _against_sympy(systems, cap)
    except ImportError:  # code before dtcc.passes.exact_lp: nothing to compare
        pass
    return found


def main() -> None:
    """Run everything and save one results file."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--programs", type=int, default=1100)
    parser.add_argument("--inputs", type=int, default=2100)
    parser.add_argument("--proofs", metavar="LABEL",
                        help="only time the proofs; store them under proofs.LABEL")
    parser.add_argument("--queries", type=int, default=400)
    parser.add_argument("--systems", type=int, default=400)
    parser.add_argument("--cap", type=float, default=30.0,
                        help="seconds after which a query or a sympy LP counts as a hang")
    add_write_flag(parser)
    args = parser.parse_args()
    if args.proofs:
        data = read_results("review.json", args.write)
        proofs = dict(data.get("proofs", {}))
        proofs.update(_proofs(args.proofs, args.queries, args.systems, args.cap))
        save("review.json", {**data, "proofs": proofs}, args.write, stamp=False)
        return
    start = time.perf_counter()
    data = {"policy": str(POLICY.relative_to(ROOT)), "verify": _verify(),
            **_robustness(), "differential": _differential(args.programs, args.inputs),
            "proofs": _proofs("after", args.queries, args.systems, args.cap)}
    data["seconds"] = round(time.perf_counter() - start, 1)
    save("review.json", data, args.write)


if __name__ == "__main__":
    main()
