"""The review tools on the README's CartPole policy, and the proven passes' differential test.

Runs, on ``tests/data/quick_cartpole.policy.json``: ``verify`` of a true and a false
property (the counterexample confirmed by the interpreter, the emitted Python and C), the
noise curve over σ (100 test episodes each) and the 10⁴-step horizon (10 episodes); then
the proven passes against the original on random programs with hostile constants and
adversarial inputs (``tests/passes/hostile.py``), counting any decision that differs.

Results: ``runs/benchmarks/results/review.json`` (``benchmarks/results/`` with ``--write``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # tests.passes.hostile builds the random programs

from results_io import add_write_flag, save  # noqa: E402

from dtcc.policy import load  # noqa: E402
from dtcc.review import verify  # noqa: E402
from dtcc.review.robustness import horizon, noise_curve  # noqa: E402
from dtcc.scoring import policy_task  # noqa: E402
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


def main() -> None:
    """Run everything and save one results file."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--programs", type=int, default=1100)
    parser.add_argument("--inputs", type=int, default=2100)
    add_write_flag(parser)
    args = parser.parse_args()
    start = time.perf_counter()
    data = {"policy": str(POLICY.relative_to(ROOT)), "verify": _verify(),
            **_robustness(), "differential": _differential(args.programs, args.inputs)}
    data["seconds"] = round(time.perf_counter() - start, 1)
    save("review.json", data, args.write)


if __name__ == "__main__":
    main()
