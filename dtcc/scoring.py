"""Greedy test of a policy file, on the test seed stream no training episode draws from."""

from __future__ import annotations

import numpy as np

from dtcc.policy import Policy
from dtcc.rl import Evaluator, TestResult
from dtcc.tasks import TaskSpec

__all__ = ["TEST_SPAWN_KEY", "test_policy"]

TEST_SPAWN_KEY = (2,)
"""Spawn key of the test stream under the run's ``SeedSequence(seed)``."""


def test_policy(policy: Policy, task: TaskSpec, episodes: int, seed: int,
                noise: float = 0.0) -> TestResult:
    """Greedy test (learning off) of a resolved policy on ``episodes`` fresh episodes.

    A continuous policy's ``Slot(k)`` leaves send row ``k`` of its own action table.
    """
    outputs = policy.program.outputs
    table = outputs.table if outputs.kind == "continuous" else None
    with Evaluator(task, None, 1, None, policy.program.features) as evaluator:
        return evaluator.evaluate(policy.program.tree, None, episodes,
                                  np.random.SeedSequence(seed, spawn_key=TEST_SPAWN_KEY), noise,
                                  table)


test_policy.__test__ = False  # type: ignore[attr-defined]  # not a pytest test
