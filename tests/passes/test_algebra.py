"""algebra: folding and canonical linear conditions that keep the decision and never raise M."""

from __future__ import annotations

import math

from hypothesis import given, settings

from dtcc.ir.interpret import interpret
from dtcc.ir.interpret import test as holds
from dtcc.ir.nodes import BinOp, Call, Compare, Const, Neg, Tree, Var
from dtcc.ir.parse import parse
from dtcc.ir.walk import expr_vars, splits
from dtcc.metrics import complexity
from dtcc.passes import algebra
from dtcc.passes.algebra import canonical, fold
from dtcc.passes.linear import compare_form
from tests.passes.helpers import examples, near_threshold
from tests.passes.trees import hyperplane_points, linear_trees, observations_in
from tests.strategies import observations, trees

NAN = math.nan


def _test(text: str) -> Compare:
    tree = algebra(parse(f"if {text} then action(0) else action(1)"))
    return splits(tree)[0].test


def test_equivalent_one_variable_conditions_share_a_form() -> None:
    assert _test("2*x[0] < 1") == _test("x[0] < 0.5") == Compare("<", Var(0), Const(0.5))
    assert _test("0.5 > x[0]") == Compare("<", Var(0), Const(0.5))
    assert _test("-x[0] < 1") == Compare(">", Var(0), Const(-1.0))
    # In doubles x/4 + 1 >= 2 already holds one ulp below 4 (2 - 2**-53 rounds to 2).
    original = parse("if x[0] / 4 + 1 >= 2 then action(0) else action(1)")
    got = _test("x[0] / 4 + 1 >= 2")
    assert got.left == Var(0) and isinstance(got.right, Const)
    below = math.nextafter(4.0, 0.0)
    for x in (math.nextafter(below, 0.0), below, 4.0):
        assert holds(got, (x,)) == holds(splits(original)[0].test, (x,))
    assert holds(got, (below,))


def test_multi_variable_tests_are_not_rearranged() -> None:
    # Reordering the terms changes the rounding: not float-exact, so not done.
    text = "0.5*x[2] + 1 + 0.25*x[0] - 3 < 0"
    assert _test(text) == splits(parse(f"if {text} then action(0) else action(1)"))[0].test


def test_zero_weights_and_ones_are_dropped() -> None:
    tree = parse("if dot([0.0, 1.0, -0.5]) < 0.3 then action(0) else action(1)")
    out = algebra(tree)
    assert splits(out)[0].test == Compare("<", BinOp("-", Var(1), BinOp("*", Const(0.5),
                                                                        Var(2))), Const(0.3))
    assert complexity(out) < complexity(tree)


def test_multi_variable_weights_are_not_rescaled() -> None:
    # Decided: only one-variable conditions are normalised; evolved weights stay readable.
    assert _test("x[0] + x[1] < 1") != _test("2*x[0] + 2*x[1] < 2")


def test_costlier_canonical_form_is_not_used() -> None:
    # x[0] < x[1] would become x[0] - x[1] < 0.0: one operand and one operation more.
    assert _test("x[0] < x[1]") == Compare("<", Var(0), Var(1))


def test_threshold_rounding_keeps_one_variable_tests_exact() -> None:
    # The bare test must agree with fl(3*x) op 1 on every double, above all around 1/3.
    for op in ("<", "<=", ">", ">="):
        test = _test(f"3*x[0] {op} 1")
        assert test.left == Var(0) and isinstance(test.right, Const)
        c = test.right.value
        original = Compare(op, BinOp("*", Const(3.0), Var(0)), Const(1.0))  # type: ignore[arg-type]
        for x in (math.nextafter(c, -1.0), c, math.nextafter(c, 2.0), 1 / 3):
            assert holds(test, (x,)) == holds(original, (x,)), (op, x)


def test_folding_is_float_exact() -> None:
    assert fold(BinOp("+", Const(0.1), Const(0.2))) == Const(0.1 + 0.2)
    assert fold(BinOp("*", Var(0), Const(1.0))) == Var(0)
    assert fold(BinOp("/", Var(0), Const(1.0))) == Var(0)
    assert fold(Neg(Neg(Var(0)))) == Var(0)
    assert fold(BinOp("-", Var(0), Const(0.0))) == Var(0)
    # x - (-0.0) is x + 0.0, which turns -0.0 into +0.0: kept.
    assert fold(BinOp("-", Var(0), Const(-0.0))) == BinOp("-", Var(0), Const(-0.0))
    assert fold(BinOp("+", Var(0), Const(0.0))) == BinOp("+", Var(0), Const(0.0))
    # Division by zero folds to inf, which is no constant: kept.
    assert fold(BinOp("/", Const(1.0), Const(0.0))) == BinOp("/", Const(1.0), Const(0.0))
    assert fold(Call("max", (Const(1.0), BinOp("*", Const(2.0), Const(3.0))))) == Const(6.0)


def test_calls_and_non_linear_are_not_rearranged() -> None:
    assert _test("abs(x[0] * 1) < 2 + 1") == Compare("<", Call("abs", (Var(0),)), Const(3.0))
    assert _test("x[0] * x[1] < 1") == Compare("<", BinOp("*", Var(0), Var(1)), Const(1.0))


def test_cancelled_condition_is_kept_for_nan() -> None:
    test = Compare("<", BinOp("-", Var(0), Var(0)), Const(1.0))
    assert canonical(test) is None
    assert _test("x[0] - x[0] < 1") == test


def test_nan_keeps_else() -> None:
    tree = parse("if 2*x[0] + 0*x[1] < 1 then action(0) else action(1)")
    out = algebra(tree)
    assert interpret(out, (NAN, 0.0)).output == interpret(tree, (NAN, 0.0)).output
    flipped = algebra(parse("if -x[0] < 1 then action(0) else action(1)"))
    assert interpret(flipped, (NAN,)).id == 1  # never "not (x >= -1)"


@settings(max_examples=examples(150), deadline=None)
@given(trees(n_inputs=3, max_leaves=8), observations_in([(-1e3, 1e3)] * 3))
def test_random_trees_keep_decision(tree: Tree, obs: tuple[float, ...]) -> None:
    out = algebra(tree)
    assert complexity(out) <= complexity(tree)
    assert algebra(out) == out
    if not near_threshold(obs, tree, out):
        assert interpret(out, obs).output == interpret(tree, obs).output


@settings(max_examples=examples(150), deadline=None)
@given(linear_trees(), observations_in([(-1.0, 1.0), (0.0, 2.0), (-1e3, 1e3)]))
def test_linear_trees_keep_decision(tree: Tree, obs: tuple[float, ...]) -> None:
    out = algebra(tree)
    assert complexity(out) <= complexity(tree)
    assert algebra(out) == out
    if not near_threshold(obs, tree, out):
        assert interpret(out, obs).output == interpret(tree, obs).output


@settings(max_examples=examples(150), deadline=None)
@given(trees(n_inputs=3, max_leaves=8), observations(3))
def test_nan_observations(tree: Tree, obs: tuple[float, ...]) -> None:
    out = algebra(tree)
    everywhere = (NAN, NAN, NAN)
    assert interpret(out, everywhere).output == interpret(tree, everywhere).output
    # A NaN in a variable the rewritten test reads still sends the input "else".
    for split in splits(out):
        rewritten = split.test not in {s.test for s in splits(tree)}
        if split.test.op != "!=" and rewritten and compare_form(split.test) is not None:
            used = set(expr_vars(split.test.left)) | set(expr_vars(split.test.right))
            probe = tuple(NAN if i in used else v for i, v in enumerate(obs))
            assert not used or not holds(split.test, probe)


@settings(max_examples=examples(150), deadline=None)
@given(linear_trees(), observations_in([(-1.0, 1.0), (0.0, 2.0), (-1e3, 1e3)]))
def test_linear_trees_keep_decision_a_few_ulps_from_each_hyperplane(
    tree: Tree, obs: tuple[float, ...]
) -> None:
    # Where the contract is decided: on the hyperplanes and 1 … 1024 ulps off them.
    out = algebra(tree)
    for probe in hyperplane_points(tree, obs):
        if not near_threshold(probe, tree, out):
            assert interpret(out, probe).output == interpret(tree, probe).output, probe
