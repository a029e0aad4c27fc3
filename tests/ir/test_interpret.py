"""The reference interpreter on hand-computed cases, IEEE corner cases included."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings

from dtcc.errors import IRError
from dtcc.ir import Compare, Leaf, Tree, evaluate, interpret, parse, parse_expr
from dtcc.ir.interpret import test as holds
from dtcc.ir.walk import leaves
from tests.strategies import observations, trees

NAN, INF = math.nan, math.inf


def fires(text: str, observation: tuple[float, ...]) -> int:
    return interpret(parse(text), observation).id


def test_thesis_phenotype_picks_the_hand_computed_leaf() -> None:
    text = "if lt(x[2], 0.01) then leaf else if gt(x[3], -0.836) then leaf else leaf"
    assert fires(text, (0.0, 0.0, 0.0, 0.0)) == 0
    assert fires(text, (0.0, 0.0, 0.01, 0.0)) == 1  # 0.01 < 0.01 is false
    assert fires(text, (0.0, 0.0, 0.5, -0.836)) == 2  # -0.836 > -0.836 is false
    assert fires(text, (0.0, 0.0, 0.5, -0.5)) == 1


def test_oblique_phenotype_left_folds_the_dot_product() -> None:
    expr = parse_expr("dot([0.5, -0.25, 0.001, 1])")
    x = (0.1, 0.7, 3.0, -0.2)
    assert evaluate(expr, x) == ((0.5 * 0.1 + -0.25 * 0.7) + 0.001 * 3.0) + 1.0 * -0.2
    text = "if lt(dot([0.5, -0.25, 0.001, 1]), -0.169) then action(0) else action(1)"
    assert interpret(parse(text), x).id == 0  # -0.322 < -0.169
    assert interpret(parse(text), (0.0, 0.0, 0.0, 0.0)).id == 1  # 0.0 < -0.169 is false


@pytest.mark.parametrize(
    ("text", "x", "expected"),
    [
        ("x[0] + x[1] * 2", (1.0, 3.0), 7.0),
        ("(x[0] + x[1]) * 2", (1.0, 3.0), 8.0),
        ("x[0] - x[1] - 1", (10.0, 3.0), 6.0),
        ("x[0] / x[1]", (1.0, 4.0), 0.25),
        ("-x[0]", (2.5,), -2.5),
        ("abs(x[0] - 5)", (2.0,), 3.0),
        ("min(x[0], x[1])", (2.0, -1.0), -1.0),
        ("max(x[0], x[1])", (2.0, -1.0), 2.0),
        ("0.1 + 0.2", (), 0.30000000000000004),
    ],
)
def test_arithmetic(text: str, x: tuple[float, ...], expected: float) -> None:
    assert evaluate(parse_expr(text), x) == expected


@pytest.mark.parametrize(
    ("text", "x", "expected"),
    [
        ("x[0] / x[1]", (1.0, 0.0), INF),
        ("x[0] / x[1]", (-1.0, 0.0), -INF),
        ("x[0] / x[1]", (1.0, -0.0), -INF),
        ("x[0] / x[1]", (-1.0, -0.0), INF),
        ("x[0] - x[1]", (INF, INF), NAN),
        ("abs(x[0])", (-INF,), INF),
        ("x[0] * 0", (INF,), NAN),
        ("min(x[0], x[1])", (NAN, 1.0), NAN),  # fmin(a, b) = b if b < a else a
        ("min(x[0], x[1])", (1.0, NAN), 1.0),
        ("max(x[0], x[1])", (NAN, 1.0), NAN),
        ("max(x[0], x[1])", (1.0, NAN), 1.0),
        ("x[0] + 1", (NAN,), NAN),
    ],
)
def test_ieee_special_values(text: str, x: tuple[float, ...], expected: float) -> None:
    got = evaluate(parse_expr(text), x)
    assert (math.isnan(got) and math.isnan(expected)) or got == expected


def test_zero_over_zero_is_nan_and_signs_of_zero_are_kept() -> None:
    assert math.isnan(evaluate(parse_expr("x[0] / x[1]"), (0.0, 0.0)))
    assert math.copysign(1.0, evaluate(parse_expr("-x[0]"), (0.0,))) == -1.0
    assert math.copysign(1.0, evaluate(parse_expr("abs(x[0])"), (-0.0,))) == 1.0


def compare(text: str) -> Compare:
    tree = parse(f"if {text} then leaf else leaf")
    assert not isinstance(tree, Leaf)
    return tree.test


@pytest.mark.parametrize("op", ["<", "<=", ">", ">=", "=="])
def test_nan_makes_comparisons_false(op: str) -> None:
    assert holds(compare(f"x[0] {op} 0"), (NAN,)) is False
    assert holds(compare(f"0 {op} x[0]"), (NAN,)) is False
    assert fires(f"if x[0] {op} x[0] then leaf else leaf", (NAN,)) == 1


def test_nan_not_equal_is_true_as_in_ieee_and_c() -> None:
    assert holds(compare("x[0] != x[0]"), (NAN,)) is True
    assert fires("if ne(x[0], 0) then leaf else leaf", (NAN,)) == 0


def test_comparisons_on_ordinary_values() -> None:
    x = (1.0, 2.0)
    results = {op: holds(compare(f"x[0] {op} x[1]"), x) for op in
               ("<", "<=", ">", ">=", "==", "!=")}
    assert results == {"<": True, "<=": True, ">": False, ">=": False, "==": False, "!=": True}
    assert holds(compare("x[0] == x[1]"), (0.0, -0.0)) is True
    assert holds(compare("x[0] < x[1]"), (-INF, INF)) is True


def test_division_by_zero_routes_through_the_tree() -> None:
    text = "if x[0] / x[1] > 1 then action(0) else action(1)"
    assert fires(text, (1.0, 0.0)) == 0  # +inf > 1
    assert fires(text, (-1.0, 0.0)) == 1  # -inf
    assert fires(text, (0.0, 0.0)) == 1  # NaN takes else


def test_numpy_and_int_observations_follow_python_float_rules() -> None:
    expr = parse_expr("x[0] / x[1]")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert evaluate(expr, np.array([1.0, 0.0])) == INF
        assert evaluate(expr, np.array([1, 0], dtype=np.int64)) == INF
    assert evaluate(expr, (1, 0)) == INF
    assert type(evaluate(parse_expr("x[0]"), np.array([2.0]))) is float


def test_short_observation_is_an_error() -> None:
    with pytest.raises(IRError, match=r"reads x\[3\] but the observation has 2 values"):
        interpret(parse("if x[3] < 0 then leaf else leaf"), (0.0, 1.0))


def test_unvisited_branch_may_read_anything() -> None:
    tree = parse("if x[0] < 0 then leaf else if x[9] < 0 then leaf else leaf")
    assert interpret(tree, (-1.0,)).id == 0


@settings(max_examples=300, deadline=None)
@given(trees(n_inputs=4, kind="discrete", n_outputs=3), observations(4))
def test_interpret_is_total_and_follows_the_tests(tree: Tree, x: tuple[float, ...]) -> None:
    leaf = interpret(tree, x)
    assert leaf in leaves(tree)
    node = tree
    while not isinstance(node, Leaf):  # the same walk, spelled with the public test()
        node = node.then if holds(node.test, x) else node.other
    assert node is leaf
