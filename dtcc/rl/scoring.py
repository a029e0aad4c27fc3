"""Greedy test of a policy file, on the test seed stream no training episode draws from."""

from __future__ import annotations

import numpy as np

from dtcc.errors import PolicyError
from dtcc.policy import Policy
from dtcc.rl import TestResult, make_evaluator
from dtcc.run.seeds import key
from dtcc.tasks import TaskSpec, get_task

__all__ = ["TEST_SPAWN_KEY", "check_fits", "policy_task", "test_policy"]

TEST_SPAWN_KEY = key("test")
"""Spawn key of the test stream under the run's ``SeedSequence(seed)``."""


def test_policy(policy: Policy, task: TaskSpec, episodes: int, seed: int,
                noise: float = 0.0, backend: str = "auto") -> TestResult:
    """Greedy test (learning off) of a resolved policy on ``episodes`` fresh episodes.

    A continuous policy's ``Slot(k)`` leaves send row ``k`` of its own action table; a
    ``Learned()`` leaf takes the action its leaf table records (as ``dtcc compile`` does).
    ``backend`` is where the episodes run (a run's finish passes its ``[fitness] backend``);
    every backend gives the same numbers.

    Raises:
        PolicyError: the policy does not fit ``task`` (see ``check_fits``).
    """
    check_fits(policy, task)
    outputs = policy.program.outputs
    table = outputs.table if outputs.kind == "continuous" else None
    evaluator = make_evaluator(task, None, 1, None, policy.program.features, backend)
    try:
        return evaluator.evaluate(policy.program.tree, policy.leaf_actions(), episodes,
                                  np.random.SeedSequence(seed, spawn_key=TEST_SPAWN_KEY), noise,
                                  table)
    finally:
        evaluator.close()


def policy_task(policy: Policy, command: str = "dtcc test") -> TaskSpec:
    """The environment a gymnasium policy names, checked to fit it (``check_fits``).

    A continuous policy for ``LunarLander-v3`` names the id gymnasium builds with
    ``continuous=True``.

    Raises:
        DtccError: not a gymnasium policy, an unknown id, or a policy that does not fit.
    """
    program = policy.program
    if program.task_kind != "gymnasium":
        raise PolicyError(command, f"a {program.task_kind!r} policy has no environment to "
                                   "run episodes in")
    lander = program.task_id == "LunarLander-v3" and program.outputs.kind == "continuous"
    task = get_task(program.task_id, **({"continuous": True} if lander else {}))
    check_fits(policy, task)
    return task


def check_fits(policy: Policy, task: TaskSpec) -> None:
    """Refuse a policy whose inputs or outputs are not the environment's.

    Without this a policy declaring 5 inputs for CartPole's 4 would be tested (it never
    reads the fifth) and compiled to code that expects 5 numbers.
    """
    program = policy.program
    if len(program.inputs) != task.n_inputs:
        raise PolicyError("task.inputs", f"the policy declares {len(program.inputs)} inputs "
                                         f"but {task.id} observes {task.n_inputs}")
    outputs = program.outputs
    wanted = "continuous" if task.output_kind == "continuous" else "discrete"
    if outputs.kind != wanted:
        raise PolicyError("task.outputs.kind", f"the policy has {outputs.kind} outputs but "
                                               f"{task.id} takes {wanted} actions")
    count = len(outputs.table[0]) if wanted == "continuous" and outputs.table else outputs.count
    if count != task.n_actions:
        what = "action components" if wanted == "continuous" else "actions"
        raise PolicyError("task.outputs", f"the policy has {count} {what} but {task.id} "
                                          f"has {task.n_actions}")


test_policy.__test__ = False  # type: ignore[attr-defined]  # not a pytest test
