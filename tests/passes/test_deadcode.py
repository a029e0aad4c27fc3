"""deadcode: remove branches proven unreachable from the path's tests and the input bounds."""

from __future__ import annotations

import math
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.errors import IRError
from dtcc.ir.interpret import interpret
from dtcc.ir.nodes import Tree
from dtcc.ir.parse import parse
from dtcc.ir.walk import leaves, splits
from dtcc.metrics import complexity
from dtcc.passes import deadcode
from tests.passes.helpers import examples, near_threshold
from tests.passes.trees import (
    BOX,
    hyperplane_points,
    linear_trees,
    observations_in,
    orthogonal_trees,
    probe_points,
)
from tests.strategies import trees

INF = math.inf


def test_nested_test_implied_by_ancestor() -> None:
    tree = parse("if x[0] < -1 then (if x[0] < 0 then action(0) else action(1)) else action(2)")
    assert deadcode(tree) == parse("if x[0] < -1 then action(0) else action(2)")


def test_nested_test_contradicted_in_else_branch() -> None:
    tree = parse("if x[0] < 0 then action(0) else (if x[0] < -1 then action(1) else action(2))")
    assert deadcode(tree) == parse("if x[0] < 0 then action(0) else action(2)")


def test_strict_and_non_strict_ends() -> None:
    # x < 1 false means x >= 1, so x <= 1 there is only possible at x = 1: not decided.
    kept = parse("if x[0] < 1 then action(0) else (if x[0] <= 1 then action(1) else action(2))")
    assert deadcode(kept) == kept
    # x <= 1 false means x > 1, so x < 1 there is impossible (the else branch stays).
    gone = parse("if x[0] <= 1 then action(0) else (if x[0] < 1 then action(1) else action(2))")
    assert deadcode(gone) == parse("if x[0] <= 1 then action(0) else action(2)")
    # The same test twice: the second is proven true (open end), renumbered.
    twice = parse("if x[0] < 1 then (if x[0] < 1 then slot(0) else slot(1)) else slot(2)")
    assert deadcode(twice) == parse("if x[0] < 1 then slot(0) else slot(2)")


def test_equality_tests() -> None:
    tree = parse("if x[0] == 2 then (if x[0] > 1 then action(0) else action(1)) else action(2)")
    assert deadcode(tree) == parse("if x[0] == 2 then action(0) else action(2)")
    ne = parse("if x[0] > 3 then (if x[0] != 2 then action(0) else action(1)) else action(2)")
    assert deadcode(ne) == parse("if x[0] > 3 then action(0) else action(2)")


def test_bounds_decide_orthogonal_tests() -> None:
    tree = parse("if x[0] > 5 then action(0) else action(1)")
    assert deadcode(tree, bounds=[(-1, 1)]) == parse("action(1)")
    assert deadcode(tree, bounds=[(-1, 5)]) == parse("action(1)")
    assert deadcode(tree, bounds=[(-1, 6)]) == tree
    assert deadcode(tree) == tree


def test_oblique_condition_impossible_within_bounds() -> None:
    # On [0,1]^2, x0 + x1 <= 2 always, so x0 + x1 > 2.5 never holds.
    tree = parse("if dot([1, 1]) > 2.5 then action(0) else action(1)")
    assert deadcode(tree, bounds=[(0, 1), (0, 1)]) == parse("action(1)")
    assert deadcode(tree, bounds=[(0, 2), (0, 1)]) == tree


def test_oblique_condition_implied_by_path_with_a_margin() -> None:
    # x0 < -0.5 and x1 < -0.5 on [-10, 10]^2 give x0 + 2 x1 < -1.5, far beyond rounding.
    tree = parse("if x[0] < -0.5 then (if x[1] < -0.5 then (if dot([1, 2]) < 0 then action(0) "
                 "else action(1)) else action(2)) else action(2)")
    box = [(-10.0, 10.0), (-10.0, 10.0)]
    assert deadcode(tree, box) == parse(
        "if x[0] < -0.5 then (if x[1] < -0.5 then action(0) else action(2)) else action(2)")
    # Unbounded inputs: the rounding of 2*x[1] has no bound (it may overflow), so no proof.
    assert deadcode(tree) == tree
    # x0 < 0, x1 < 0 let x0 + 2 x1 come arbitrarily close to 0: no margin, no proof.
    touching = parse("if x[0] < 0 then (if x[1] < 0 then (if dot([1, 2]) < 0 then action(0) "
                     "else action(1)) else action(2)) else action(2)")
    assert deadcode(touching, box) == touching


def test_oblique_ancestor_decides_orthogonal_child() -> None:
    # x0 + x1 < 1 with x1 >= 0 (bounds) implies x0 < 1 + rounding, so x0 >= 1.5 is impossible.
    tree = parse("if x[0] + x[1] < 1 then (if x[0] >= 1.5 then action(0) else action(1)) "
                 "else action(2)")
    assert deadcode(tree, bounds=[(-1e6, 1e6), (0, 1e6)]) == parse(
        "if x[0] + x[1] < 1 then action(1) else action(2)")
    assert deadcode(tree, bounds=[(-1e6, 1e6), (-1e6, 1e6)]) == tree
    assert deadcode(tree) == tree


def test_non_linear_tests_are_left_alone() -> None:
    tree = parse("if x[0] * x[0] < -1 then action(0) else action(1)")
    assert deadcode(tree, bounds=[(-1, 1)]) == tree
    calls = parse("if abs(x[0]) < -1 then action(0) else action(1)")
    assert deadcode(calls) == calls
    # ...and teach nothing to the tests below them.
    below = parse("if x[0] * x[1] < 0 then (if x[0] * x[1] < 0 then action(0) else action(1)) "
                  "else action(2)")
    assert deadcode(below) == below


def test_constant_tests() -> None:
    assert deadcode(parse("if 1 < 2 then action(0) else action(1)")) == parse("action(0)")
    assert deadcode(parse("if x[0] - x[0] > 1 then action(0) else action(1)"),
                    [(-1e6, 1e6)]) == parse("action(1)")


def test_bad_bounds_raise() -> None:
    with pytest.raises(IRError):
        deadcode(parse("leaf"), bounds=[(1, 0)])
    with pytest.raises(IRError):
        deadcode(parse("leaf"), bounds=[(math.nan, 0)])


def _check(tree: Tree, pruned: Tree, obs: tuple[float, ...]) -> None:
    assert interpret(pruned, obs).output == interpret(tree, obs).output, obs


@settings(max_examples=examples(200), deadline=None)
@given(orthogonal_trees(), st.randoms(use_true_random=False), observations_in(BOX))
def test_orthogonal_exact_on_thresholds_and_bounds(
    tree: Tree, rnd: random.Random, obs: tuple[float, ...]
) -> None:
    pruned = deadcode(tree, bounds=BOX)
    assert complexity(pruned) <= complexity(tree)
    assert deadcode(pruned, bounds=BOX) == pruned
    assert len(leaves(pruned)) <= len(leaves(tree))
    _check(tree, pruned, obs)
    points = probe_points(tree, BOX)
    for _ in range(40):
        probe = tuple(rnd.choice([p for p in points if lo <= p <= hi]) for lo, hi in BOX)
        _check(tree, pruned, probe)


@settings(max_examples=examples(60), deadline=None)
@given(linear_trees(), observations_in(BOX))
def test_linear_trees_keep_decision(tree: Tree, obs: tuple[float, ...]) -> None:
    pruned = deadcode(tree, bounds=BOX)
    assert complexity(pruned) <= complexity(tree)
    assert deadcode(pruned, bounds=BOX) == pruned
    if not near_threshold(obs, tree):
        _check(tree, pruned, obs)


@settings(max_examples=examples(100), deadline=None)
@given(trees(n_inputs=3, max_leaves=8), observations_in(BOX))
def test_random_trees_keep_decision(tree: Tree, obs: tuple[float, ...]) -> None:
    pruned = deadcode(tree)
    assert complexity(pruned) <= complexity(tree)
    assert len(splits(pruned)) <= len(splits(tree))
    if not near_threshold(obs, tree):
        _check(tree, pruned, obs)


def test_oblique_equalities_use_the_lp() -> None:
    tree = parse("if x[0] + x[1] == 1 then (if x[0] + x[1] > 0.5 then action(0) else action(1))"
                 " else action(2)")
    box = [(-1e6, 1e6)] * 2
    assert deadcode(tree, box) == parse("if x[0] + x[1] == 1 then action(0) else action(2)")
    ne = parse("if x[0] + x[1] != 1 then action(0) else "
               "(if x[0] + x[1] < 0.9 then action(1) else action(2))")
    assert deadcode(ne, box) == parse("if x[0] + x[1] != 1 then action(0) else action(2)")
    # x0 - x1 == 0 and x0 + x1 == 2 pin x0 = x1 = 1 (up to rounding); x0 < 0.99 is impossible.
    pinned = parse("if x[0] - x[1] == 0 then (if x[0] + x[1] == 2 then (if x[0] < 0.99 then "
                   "action(0) else action(1)) else action(2)) else action(2)")
    assert deadcode(pinned, box) == parse("if x[0] - x[1] == 0 then (if x[0] + x[1] == 2 then "
                                     "action(1) else action(2)) else action(2)")


def test_input_free_tests_follow_float_semantics() -> None:
    # Over the reals 0.1 + 0.2 > 0.3 (their doubles), in floats too; 1/0 is +inf at run time.
    assert deadcode(parse("if 0.1 + 0.2 > 0.3 then action(0) else action(1)")) == \
        parse("action(0)")
    assert deadcode(parse("if 1 / 0 > 1e300 then action(0) else action(1)")) == \
        parse("action(0)")
    assert deadcode(parse("if abs(-2) < 1 then action(0) else action(1)")) == parse("action(1)")


@settings(max_examples=examples(60), deadline=None)
@given(linear_trees(), observations_in(BOX))
def test_linear_trees_keep_decision_a_few_ulps_from_each_hyperplane(
    tree: Tree, obs: tuple[float, ...]
) -> None:
    pruned = deadcode(tree, bounds=BOX)
    for probe in hyperplane_points(tree, obs, BOX):
        if not near_threshold(probe, tree):
            _check(tree, pruned, probe)


def test_bare_tests_on_the_path_bound_the_rounding_of_later_ones() -> None:
    # x1 is unbounded, but the path keeps it in [-1, 1]: x0 + 2 x1 < 10 is then sure.
    tree = parse("if x[1] > -1 then (if x[1] < 1 then (if dot([1, 2]) < 10 then action(0) "
                 "else action(1)) else action(2)) else action(2)")
    box = [(-1.0, 1.0)]
    assert deadcode(tree, box) == parse(
        "if x[1] > -1 then (if x[1] < 1 then action(0) else action(2)) else action(2)")
    assert deadcode(parse("if dot([1, 2]) < 10 then action(0) else action(1)"), box) == \
        parse("if dot([1, 2]) < 10 then action(0) else action(1)")
