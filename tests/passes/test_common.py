"""What every pass promises: pure, renumbered, deep trees fine, the package surface."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from hypothesis import given, settings

import dtcc.passes
from dtcc.ir.nodes import Action, Compare, Const, Leaf, Split, Tree, Var
from dtcc.ir.walk import depth, leaves
from dtcc.passes import algebra, deadcode, merge
from tests.passes.helpers import examples
from tests.strategies import trees

PASSES: list[Callable[[Tree], Tree]] = [algebra, deadcode, merge]


def test_public_surface() -> None:
    assert {"algebra", "deadcode", "merge"} <= set(dtcc.passes.__all__)
    assert all(callable(getattr(dtcc.passes, name)) for name in dtcc.passes.__all__)


def _chain(n: int) -> Tree:
    tree: Tree = Leaf(0, Action(0))
    for i in range(n):
        tree = Split(Compare("<", Var(i % 3), Const(float(i))), Leaf(0, Action(1)), tree)
    return tree


@pytest.mark.parametrize("run", PASSES)
def test_deep_trees(run: Callable[[Tree], Tree]) -> None:
    tree = _chain(300)
    out = run(tree)
    assert depth(out) <= 300
    assert [leaf.id for leaf in leaves(out)] == list(range(len(leaves(out))))


def test_deadcode_shortens_a_contradictory_chain() -> None:
    # else-branch of x0 < k means x0 >= k, so a later x0 < k - 3 is impossible.
    assert depth(deadcode(_chain(30))) == 3  # one test per input survives


@pytest.mark.parametrize("run", PASSES)
def test_lone_leaf(run: Callable[[Tree], Tree]) -> None:
    assert run(Leaf(0, Action(2))) == Leaf(0, Action(2))


@settings(max_examples=examples(60), deadline=None)
@given(trees(n_inputs=3, max_leaves=8))
def test_ids_renumbered_and_input_untouched(tree: Tree) -> None:
    before = repr(tree)
    for run in PASSES:
        out = run(tree)
        assert [leaf.id for leaf in leaves(out)] == list(range(len(leaves(out))))
    assert repr(tree) == before
