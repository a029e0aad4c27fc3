"""The exact LP behind the proofs: checked answers, a time limit, and sympy's failures.

``lp_cases.json`` holds two systems on which sympy 1.14's ``linprog`` (what ``deadcode``
used before) fails: one it does not answer within minutes, one where its "optimal" point
breaks 8 of 13 rows. The proofs must answer both, exactly and in time.
"""

from __future__ import annotations

import json
import math
import random
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

from dtcc.ir.parse import parse
from dtcc.passes import deadcode
from dtcc.passes.deadcode import canonical, feasible, witness
from dtcc.passes.exact_lp import (
    Deadline,
    Feasible,
    Infeasible,
    Row,
    Timeout,
    certifies,
    fourier_motzkin,
    satisfies,
    simplex,
    solve,
)
from dtcc.passes.linear import Constraint, Linear

CASES: dict[str, Any] = json.loads((Path(__file__).parent / "lp_cases.json").read_text())
FREE = ((-math.inf, math.inf),) * 3


def _rows(name: str) -> list[Row]:
    return [Row(tuple(Fraction(a) for a in row["a"]), "<", Fraction(row["b"]))
            for row in CASES[name]["rows"]]


def _constraints(name: str) -> list[Constraint]:
    """The same rows as ``deadcode`` states them: ``a·x - b < 0``."""
    return [Constraint(Linear.of(dict(enumerate(row.coeffs)), -row.rhs), "<")
            for row in _rows(name)]


def _sympy_matrices(name: str) -> tuple[list[list[Fraction]], list[Fraction], list[Fraction]]:
    """``A_ub, b_ub, c`` exactly as the old ``deadcode`` handed them to ``linprog``."""
    upper = [[*row.coeffs, *(-c for c in row.coeffs), Fraction(1), Fraction(-1)]
             for row in _rows(name)]
    limits = [row.rhs for row in _rows(name)]
    at = CASES[name]["cap_at"]
    upper.insert(at, [Fraction(0)] * 6 + [Fraction(1), Fraction(-1)])
    limits.insert(at, Fraction(1))
    return upper, limits, [Fraction(0)] * 6 + [Fraction(-1), Fraction(1)]


_SYMPY = """
import json, sys
from fractions import Fraction as F
from sympy.solvers.simplex import linprog
a, b, c = json.loads(sys.stdin.read())
print(linprog([F(v) for v in c], [[F(v) for v in r] for r in a], [F(v) for v in b]))
"""


@pytest.mark.slow
def test_sympy_hangs_on_the_case_that_the_exact_lp_answers_in_milliseconds() -> None:
    # The defect this module exists for, shown on the real sympy in a child process.
    upper, limits, cost = _sympy_matrices("hangs")
    text = json.dumps([[[str(v) for v in r] for r in upper], [str(v) for v in limits],
                       [str(v) for v in cost]])
    with pytest.raises(subprocess.TimeoutExpired):
        subprocess.run([sys.executable, "-c", _SYMPY], input=text, capture_output=True,
                       text=True, timeout=20)
    start = time.perf_counter()
    answer = solve(_rows("hangs"), 3, Deadline(2.0))
    assert time.perf_counter() - start < 1.0
    assert isinstance(answer, Infeasible) and certifies(_rows("hangs"), answer.multipliers, 3)


def test_the_hanging_system_is_decided_in_time_by_deadcode() -> None:
    start = time.perf_counter()
    assert feasible(_constraints("hangs"), FREE, Deadline(2.0)) is False
    assert witness(_constraints("hangs"), FREE, Deadline(2.0)) is None
    assert time.perf_counter() - start < 2.0


@contextmanager
def _alarm(seconds: float) -> Iterator[None]:
    """Interrupt a call (sympy's simplex is pure Python, so a signal stops it)."""
    def stop(signum: int, frame: object) -> None:
        raise TimeoutError

    old = signal.signal(signal.SIGALRM, stop)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def test_sympys_wrong_optimum_is_not_what_the_proofs_use() -> None:
    from sympy.solvers.simplex import linprog

    upper, limits, cost = _sympy_matrices("wrong")
    with _alarm(20):
        _, point = linprog(cost, upper, limits)
    values = [Fraction(v) for v in point]
    broken = sum(sum((a * v for a, v in zip(row, values, strict=True)), Fraction(0)) > b
                 for row, b in zip(upper, limits, strict=True))
    assert broken == 8  # the real sympy's "optimum" t = 1 breaks its own rows...
    # ...and the system has no solution at all: the old proof lost a "holds" here.
    answer = solve(_rows("wrong"), 3, Deadline(2.0))
    assert isinstance(answer, Infeasible) and certifies(_rows("wrong"), answer.multipliers, 3)
    assert feasible(_constraints("wrong"), FREE, Deadline(2.0)) is False
    assert witness(_constraints("wrong"), FREE, Deadline(2.0)) is None


def _big_system(n: int = 8, m: int = 60, seed: int = 3) -> list[Row]:
    rng = random.Random(seed)
    return [Row(tuple(Fraction(rng.random()) - Fraction(1, 2) for _ in range(n)),
                rng.choice(("<", "<=")), Fraction(rng.random())) for _ in range(m)]


def test_the_time_limit_answers_timeout_never_a_guess() -> None:
    rows = _big_system()
    start = time.perf_counter()
    with pytest.raises(Timeout):
        solve(rows, 8, Deadline(0.0))
    with pytest.raises(Timeout):
        fourier_motzkin(rows, 8, Deadline(0.0))
    assert time.perf_counter() - start < 1.0
    assert isinstance(solve(rows, 8, Deadline(30.0)), Feasible | Infeasible)


def test_deadcode_keeps_a_split_whose_proof_runs_out_of_time() -> None:
    # x0 + x1 < 1 on the path makes x0 + x1 < 2 always true: proven with time, kept without.
    tree = parse("if x[0] + x[1] < 1 then (if x[0] + x[1] < 2 then action(0) else action(1))"
                 " else action(2)")
    box = ((-1.0, 1.0), (-1.0, 1.0))
    assert deadcode(tree, box) == parse("if x[0] + x[1] < 1 then action(0) else action(2)")
    other = ((-2.0, 2.0), (-2.0, 2.0))  # not a question answered (and remembered) above
    assert deadcode(tree, other, timeout=0.0) == tree
    assert deadcode(tree, other) != tree


def _random_rows(rng: random.Random) -> tuple[list[Row], int]:
    width = rng.randint(1, 4)
    rows = []
    for _ in range(rng.randint(1, 9)):
        coeffs = tuple(Fraction(rng.randint(-3, 3)) for _ in range(width))
        rel = rng.choice(("<", "<=", "<=", "=="))
        rows.append(Row(coeffs, rel, Fraction(rng.randint(-4, 4))))  # type: ignore[arg-type]
    return rows, width


def _evidence(rows: list[Row], width: int, answer: Feasible | Infeasible | None) -> bool:
    if isinstance(answer, Feasible):
        return satisfies(rows, answer.point)
    return isinstance(answer, Infeasible) and certifies(rows, answer.multipliers, width)


def test_simplex_and_fourier_motzkin_agree_with_checked_evidence() -> None:
    rng = random.Random(7)
    seen = {"feasible": 0, "infeasible": 0}
    for _ in range(300):
        rows, width = _random_rows(rng)
        fast = simplex(rows, width, [row.rel == "<" for row in rows], Deadline(5.0))
        slow = fourier_motzkin(rows, width, Deadline(5.0))
        assert _evidence(rows, width, fast), rows
        if slow is not None:  # it may give up on a large elimination, never be wrong
            assert _evidence(rows, width, slow) and type(slow) is type(fast), rows
        seen["feasible" if isinstance(fast, Feasible) else "infeasible"] += 1
    assert min(seen.values()) > 50, seen


def test_the_checks_refuse_wrong_evidence() -> None:
    rows = [Row((Fraction(1),), "<", Fraction(0)), Row((Fraction(-1),), "<=", Fraction(0))]
    answer = solve(rows, 1, Deadline(1.0))  # x < 0 and x >= 0: infeasible
    assert isinstance(answer, Infeasible) and certifies(rows, answer.multipliers, 1)
    assert not certifies(rows, (Fraction(1), Fraction(2)), 1)  # Σ y a != 0
    assert not certifies(rows, (Fraction(-1), Fraction(-1)), 1)  # negative weights
    assert not certifies(rows[1:], (Fraction(1),), 1)
    assert not satisfies(rows[:1], (Fraction(0),))  # 0 < 0 is false: strict is strict
    assert satisfies(rows[1:], (Fraction(0),))


def test_against_sympy_on_the_same_small_problems() -> None:
    # Where sympy and the exact LP disagree, sympy's point must be the one that fails.
    from sympy.solvers.simplex import InfeasibleLPError, linprog

    rng = random.Random(11)
    compared = wrong = 0
    for _ in range(60):
        rows, width = _random_rows(rng)
        rows = [Row(r.coeffs, "<=", r.rhs) for r in rows if r.rel != "=="]
        if not rows:
            continue
        mine = solve(rows, width, Deadline(5.0))
        upper = [[*r.coeffs, *(-c for c in r.coeffs)] for r in rows]
        try:
            with _alarm(5):
                _, point = linprog([Fraction(0)] * (2 * width), upper, [r.rhs for r in rows])
        except InfeasibleLPError:
            point = None
        except TimeoutError:
            continue
        compared += 1
        if (point is not None) != isinstance(mine, Feasible):
            assert point is not None, rows  # sympy never wrongly said infeasible here
            x = [Fraction(point[j]) - Fraction(point[width + j]) for j in range(width)]
            assert not satisfies(rows, x), rows
            wrong += 1
    assert compared >= 40 and wrong <= compared // 4, (compared, wrong)


def test_row_order_is_canonical() -> None:
    half = Fraction(1, 2)
    rows = [Constraint(Linear.of({0: Fraction(1), 1: Fraction(1)}, -Fraction(1)), "<"),
            Constraint(Linear.of({0: -Fraction(1), 1: half}, -half), "<="),
            Constraint(Linear.of({0: half, 1: -Fraction(3)}, Fraction(0)), "<"),
            Constraint(Linear.of({0: Fraction(2), 1: Fraction(1)}, -Fraction(3)), "<=")]
    assert canonical(rows) == canonical(reversed(rows)) == canonical(rows + rows[:3])
    first = witness(rows, FREE, Deadline(2.0))
    assert first is not None and first == witness(list(reversed(rows)), FREE, Deadline(2.0))
