"""merge: collapse splits whose sides decide identically, never learned leaves."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.ir.interpret import interpret
from dtcc.ir.nodes import Action, Compare, Const, Leaf, Learned, Slot, Split, Tree, Value, Var
from dtcc.ir.parse import parse
from dtcc.ir.walk import leaves, splits
from dtcc.metrics import complexity
from dtcc.passes import merge
from dtcc.passes.merge import _same_decision
from tests.passes.helpers import examples
from tests.passes.trees import orthogonal_trees, probe_points
from tests.strategies import observations, trees


def test_equal_actions_merge() -> None:
    tree = parse("if x[0] < 0 then action(1) else action(1)")
    assert merge(tree) == Leaf(0, Action(1))


def test_learned_leaves_never_merge() -> None:
    tree = parse("if x[0] < 0 then leaf else leaf")
    assert merge(tree) == tree
    nested = parse("if x[0] < 0 then (if x[1] < 1 then leaf else action(0)) "
                   "else (if x[1] < 1 then leaf else action(0))")
    assert merge(nested) == nested


def test_different_outputs_stay() -> None:
    for a, b in [(Action(0), Action(1)), (Slot(0), Action(0)), (Value(1.0), Value(2.0))]:
        tree = Split(Compare("<", Var(0), Const(0.0)), Leaf(0, a), Leaf(1, b))
        assert merge(tree) == tree


def test_merge_cascades_to_fixed_point() -> None:
    tree = parse("if x[0] < 0 then (if x[1] < 1 then action(2) else action(2)) "
                 "else (if x[2] > 3 then action(2) else action(2))")
    assert merge(tree) == Leaf(0, Action(2))


def test_equal_subtrees_ignoring_ids_merge_and_renumber() -> None:
    sub = "(if x[1] < 1 then slot(0) else slot(1))"
    tree = parse(f"if x[2] < 0 then action(0) else (if x[0] < 0 then {sub} else {sub})")
    merged = merge(tree)
    assert merged == parse(f"if x[2] < 0 then action(0) else {sub}")
    assert [leaf.id for leaf in leaves(merged)] == [0, 1, 2]


def _no_mergeable_split(tree: Tree) -> bool:
    return not any(_same_decision(s.then, s.other) for s in splits(tree))


@settings(max_examples=examples(150), deadline=None)
@given(trees(n_inputs=3, max_leaves=10), observations(3))
def test_merge_keeps_decision_on_any_input(tree: Tree, obs: tuple[float, ...]) -> None:
    merged = merge(tree)
    assert interpret(merged, obs).output == interpret(tree, obs).output
    assert complexity(merged) <= complexity(tree)
    assert merge(merged) == merged
    assert _no_mergeable_split(merged)


@settings(max_examples=examples(150), deadline=None)
@given(orthogonal_trees(), st.randoms(use_true_random=False))
def test_merge_on_orthogonal_trees(tree: Tree, rnd: random.Random) -> None:
    merged = merge(tree)
    assert complexity(merged) <= complexity(tree)
    assert merge(merged) == merged and _no_mergeable_split(merged)
    points = probe_points(tree, [])
    for obs in (tuple(rnd.choice(points) for _ in range(3)) for _ in range(40)):
        assert interpret(merged, obs).output == interpret(tree, obs).output


def test_learned_leaf_identity_is_kept() -> None:
    tree = Split(Compare("<", Var(0), Const(0.0)), Leaf(0, Learned()), Leaf(1, Action(0)))
    assert merge(tree) == tree
