"""Simplification of a continuous (slot-leaf) MountainCarContinuous policy."""

import json
import math

import pytest

from dtcc.emit import render
from dtcc.ir import parse
from dtcc.ir.nodes import Slot
from dtcc.ir.program import Outputs, Program, Signature
from dtcc.ir.walk import leaves
from dtcc.passes.simplify import simplify
from dtcc.policy import LeafStats, Policy, loads
from dtcc.rl.scoring import test_policy
from dtcc.tasks import get_task

CAR = get_task("MountainCarContinuous-v0")
TABLE = ((-1.0,), (1.0,), (0.25,))
# `position < -2` is impossible (the space starts at -1.2: proof); `position > 0.5` is never
# reached (the episode ends at 0.45, but the space allows 0.6: only visits can drop it);
# the two `velocity < -1` sides send the same slot (merge).
TEXT = ("if position < -2 then slot(2) else "
        "if velocity < 0 then (if velocity < -1 then slot(0) else slot(0)) "
        "else (if position > 0.5 then slot(2) else slot(1))")


def _policy() -> Policy:
    signature = Signature(CAR.signature.input_names, "continuous", len(TABLE))
    program = Program(CAR.inputs, parse(TEXT, signature),
                      Outputs("continuous", CAR.actions, TABLE, CAR.action_units),
                      task_id=CAR.id)
    return Policy(program, {leaf.id: LeafStats(action=leaf.output.k)  # type: ignore[union-attr]
                            for leaf in leaves(program.tree)})


@pytest.mark.e2e
def test_slot_leaves_are_simplified_and_keep_the_score() -> None:
    before = test_policy(_policy(), CAR, 5, 0)
    assert before.mean > 85  # pushes with the velocity: reaches the goal
    done = simplify(_policy(), CAR, episodes=5)
    assert done.proven_removed == 2 and done.empirical_removed == 1
    assert done.after.splits == 1 and done.after.test_mean == before.mean
    assert all(isinstance(leaf.output, Slot) for leaf in leaves(done.policy.program.tree))
    assert [s.action for s in done.policy.leaves.values()] == [0, 1]
    shares = [s.coverage or 0.0 for s in done.policy.leaves.values()]
    assert math.isclose(sum(shares), 1.0)
    again = loads(json.dumps(done.policy.to_json()))
    assert again.program.outputs == done.policy.program.outputs
    files = {name for target in ("python", "c", "markdown")
             for name in render(done.policy, target, "policy")}
    assert files == {"policy.py", "policy.h", "policy.c", "policy.md"}
