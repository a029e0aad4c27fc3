"""The type checker: inputs that exist, leaves that fit the task's kind of output."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from dtcc.errors import IRError
from dtcc.ir import (
    Action,
    BinOp,
    Call,
    Compare,
    Const,
    Leaf,
    Learned,
    Neg,
    Output,
    Signature,
    Slot,
    Split,
    Tree,
    Value,
    Var,
    typecheck,
)
from dtcc.ir.walk import tree_vars
from tests.strategies import trees

INPUTS = ("a", "b", "c", "d")
DISCRETE = Signature(INPUTS, "discrete", 3)
CLASSES = Signature(INPUTS, "classes", 3)
CONTINUOUS = Signature(INPUTS, "continuous", 3)
REGRESSION = Signature(INPUTS, "regression", 0)


def split(left: Tree, right: Tree, index: int = 0) -> Split:
    return Split(Compare("<", Var(index), Const(0.5)), left, right)


def problem(tree: Tree, task: Signature) -> str:
    with pytest.raises(IRError) as err:
        typecheck(tree, task)
    return str(err.value)


def test_variable_index_out_of_range_names_the_path() -> None:
    deep = BinOp("+", Const(1.0), Neg(Call("max", (Var(0), Var(4)))))
    tree = split(Leaf(0, Learned()), Split(Compare(">=", Var(1), deep), Leaf(1, Learned()),
                                           Leaf(2, Learned())))
    assert problem(tree, DISCRETE) == (
        "tree.else.if.args[1].args[1].args[0].args[1]: "
        "x[4] is out of range (the task has 4 inputs)"
    )


def test_slot_in_a_discrete_task() -> None:
    tree = split(Leaf(0, Learned()), Leaf(1, Slot(0)))
    assert problem(tree, DISCRETE) == (
        "tree.else.output: leaf 1: slot(0) does not fit a discrete task "
        "(expected leaf or action(k))"
    )


def test_value_in_a_discrete_task() -> None:
    assert problem(Leaf(0, Value(1.5)), DISCRETE) == (
        "tree.output: leaf 0: value(1.5) does not fit a discrete task "
        "(expected leaf or action(k))"
    )


def test_action_beyond_the_number_of_actions() -> None:
    tree = split(split(Leaf(0, Action(2)), Leaf(1, Action(3))), Leaf(2, Learned()))
    assert problem(tree, DISCRETE) == (
        "tree.then.else.output: leaf 1: action(3) is out of range (the task has 3 outputs)"
    )


@pytest.mark.parametrize(
    ("output", "task", "message"),
    [
        (Action(0), CONTINUOUS, "action(0) does not fit a continuous task (expected leaf or "
                                "slot(k))"),
        (Slot(3), CONTINUOUS, "slot(3) is out of range (the task has 3 slots)"),
        (Learned(), REGRESSION, "leaf does not fit a regression task (expected value(v))"),
        (Action(0), REGRESSION, "action(0) does not fit a regression task (expected value(v))"),
        (Slot(1), CLASSES, "slot(1) does not fit a classes task (expected leaf or action(k))"),
        (Action(5), CLASSES, "action(5) is out of range (the task has 3 outputs)"),
    ],
)
def test_outputs_that_do_not_fit(output: Output, task: Signature, message: str) -> None:
    assert problem(Leaf(0, output), task) == f"tree.output: leaf 0: {message}"


@pytest.mark.parametrize(
    ("output", "task"),
    [
        (Learned(), DISCRETE), (Action(2), DISCRETE), (Learned(), CLASSES), (Action(2), CLASSES),
        (Learned(), CONTINUOUS), (Slot(2), CONTINUOUS), (Value(-3.0), REGRESSION),
    ],
)
def test_outputs_that_fit(output: Output, task: Signature) -> None:
    typecheck(Leaf(0, output), task)


def test_first_problem_in_preorder_is_reported() -> None:
    tree = split(Leaf(0, Slot(0)), Leaf(1, Value(1.0)), index=9)
    assert problem(tree, DISCRETE).startswith("tree.if.args[0]: x[9] is out of range")


@pytest.mark.parametrize(
    ("kind", "task"),
    [("discrete", DISCRETE), ("classes", CLASSES), ("continuous", CONTINUOUS),
     ("regression", REGRESSION)],
)
def test_random_trees_of_the_right_kind_typecheck(kind: str, task: Signature) -> None:
    @settings(max_examples=50, deadline=None)
    @given(trees(n_inputs=4, kind=kind, n_outputs=3))
    def check(tree: Tree) -> None:
        typecheck(tree, task)

    check()


@settings(max_examples=100, deadline=None)
@given(trees(n_inputs=5, kind="discrete", n_outputs=3))
def test_random_trees_reading_a_missing_input_fail(tree: Tree) -> None:
    if 4 in tree_vars(tree):
        with pytest.raises(IRError, match="x\\[4\\] is out of range"):
            typecheck(tree, DISCRETE)
    else:
        typecheck(tree, DISCRETE)
