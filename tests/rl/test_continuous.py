"""Q-learning over the slots of an action table, on the real MountainCarContinuous-v0."""

from __future__ import annotations

import pytest

from dtcc.errors import DtccError
from dtcc.ir.nodes import Compare, Const, Leaf, Learned, Slot, Split, Var
from dtcc.rl import Evaluator, QParams, evaluate_greedy, resolve_leaves, train
from dtcc.tasks import get_task

CAR = get_task("MountainCarContinuous-v0")
# "push in the direction of the velocity": the thesis' Figure 4.3 policy.
PUMP = Split(Compare("<", Var(1), Const(0.0)), Leaf(0, Slot(0)), Leaf(1, Slot(1)))
LEARNED = Split(Compare("<", Var(1), Const(0.0)), Leaf(0, Learned()), Leaf(1, Learned()))
FULL = ((-1.0,), (1.0,))


def test_fixed_slots_send_their_rows_to_the_environment() -> None:
    solved = evaluate_greedy(PUMP, None, CAR, 5, seed=3, table=FULL)
    assert solved.mean > 85 and solved.steps < 5 * 200  # bang-bang: ~89, arrives fast
    # the same tree with the rows swapped pushes against the velocity and never arrives
    stuck = evaluate_greedy(PUMP, None, CAR, 2, seed=3, table=FULL[::-1])
    assert stuck.mean < 0 and stuck.steps == 2 * 999
    weak = evaluate_greedy(PUMP, None, CAR, 2, seed=3, table=((-0.1,), (0.1,)))
    assert weak.returns != solved.returns[:2]


def test_learned_leaves_learn_over_slots_and_are_deterministic() -> None:
    table = ((-1.0,), (0.0,), (1.0,))
    params = QParams(epsilon=1.0, epsilon_decay=0.99, decay_per="step", learning_rate="auto")
    first = train(LEARNED, CAR, params, 3, 11, table=table)
    assert first == train(LEARNED, CAR, params, 3, 11, table=table)
    assert all(len(row) == 3 for row in first.q)  # one value per slot, not per component
    assert sum(map(sum, first.visits)) == first.steps
    assert first != train(LEARNED, CAR, params, 3, 11, table=((-1.0,), (0.5,), (1.0,)))


def test_resolved_learned_leaves_become_slots() -> None:
    assert resolve_leaves(LEARNED, {0: 0, 1: 1}, slots=True) == PUMP


def test_bad_tables_are_refused() -> None:
    with Evaluator(CAR) as evaluator:
        with pytest.raises(DtccError, match="rows of 1 numbers"):
            evaluator.train(LEARNED, 0, ((1.0, 2.0),))
        with pytest.raises(DtccError, match="not a slot below 2"):
            evaluator.evaluate(Leaf(0, Slot(2)), None, 1, 0, table=FULL)
