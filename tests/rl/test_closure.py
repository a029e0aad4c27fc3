from __future__ import annotations

import math

import pytest
from hypothesis import given, settings

from dtcc.errors import IRError
from dtcc.ir.interpret import interpret
from dtcc.ir.nodes import Action, BinOp, Call, Compare, Const, Leaf, Learned, Split, Tree, Var
from dtcc.ir.walk import depth, number_leaves
from dtcc.rl import closure
from dtcc.rl.closure import closure_source, compile_tree
from tests.strategies import observations, trees


@settings(max_examples=300, deadline=None)
@given(trees(n_inputs=4), observations(4))
def test_closure_matches_the_interpreter(tree: Tree, obs: tuple[float, ...]) -> None:
    assert compile_tree(tree, 4)(obs) == interpret(tree, obs).id


@settings(max_examples=150, deadline=None)
@given(trees(n_inputs=3), observations(3))
def test_table_evaluator_matches_the_interpreter(tree: Tree, obs: tuple[float, ...]) -> None:
    if isinstance(tree, Split):
        assert closure._table_policy(tree, 3)(obs) == interpret(tree, obs).id


def test_division_by_zero_and_nan_follow_ieee() -> None:
    # x0 / x1 < 1: 1/0 = inf (else), -1/0 = -inf (then), 0/0 = NaN (else).
    tree = Split(Compare("<", BinOp("/", Var(0), Var(1)), Const(1.0)),
                 Leaf(0, Learned()), Leaf(1, Learned()))
    policy = compile_tree(tree)
    for obs in [(1.0, 0.0), (-1.0, 0.0), (0.0, 0.0), (math.nan, 1.0), (math.inf, math.inf)]:
        assert policy(obs) == interpret(tree, obs).id
    assert [policy(o) for o in [(1.0, 0.0), (-1.0, -0.0), (0.0, 0.0)]] == [1, 1, 1]
    assert policy((-1.0, 0.0)) == 0


def test_helpers_only_when_needed() -> None:
    plain = Split(Compare("<", BinOp("+", Var(2), Var(3)), Const(0.0)),
                  Leaf(0, Action(0)), Leaf(1, Action(1)))
    text = closure_source(plain)
    assert "div(" not in text and "fmin" not in text and "x0" not in text
    assert "x2 = obs[2]" in text and "if x2 + x3 < 0.0:" in text
    minmax = Split(Compare(">=", Call("max", (Var(0), BinOp("/", Var(1), Const(2.0)))),
                           Const(0.5)), Leaf(0, Action(0)), Leaf(1, Action(1)))
    assert "fmax(" in closure_source(minmax) and "div(x1, 2.0)" in closure_source(minmax)


def _chain(levels: int) -> Tree:
    tree: Tree = Leaf(0, Learned())
    for level in range(levels):
        test = Compare("<" if level % 2 else ">=", Var(level % 4), Const(level / levels - 0.5))
        tree = Split(test, Leaf(0, Learned()), tree) if level % 3 else Split(
            test, tree, Leaf(0, Learned()))
    return number_leaves(tree)


def test_deep_tree_falls_back_to_the_table_evaluator() -> None:
    deep = _chain(300)
    assert depth(deep) == 300
    with pytest.raises((SyntaxError, RecursionError)):
        compile(closure_source(deep), "<test>", "exec")  # CPython refuses this nesting
    policy = compile_tree(deep, 4)
    assert "_table_policy" in policy.__qualname__
    for k in range(200):
        obs = tuple(math.sin(k * 0.37 + i) for i in range(4))
        assert policy(obs) == interpret(deep, obs).id


def test_moderately_deep_tree_compiles_nested() -> None:
    tree = _chain(closure.MAX_NESTED_DEPTH)
    policy = compile_tree(tree, 4)
    assert "_table_policy" not in policy.__qualname__
    for k in range(50):
        obs = tuple(math.cos(k * 0.91 + i) for i in range(4))
        assert policy(obs) == interpret(tree, obs).id


def test_cache_returns_the_same_function_and_is_bounded(monkeypatch: pytest.MonkeyPatch) -> None:
    closure.clear_cache()
    monkeypatch.setattr(closure, "_CACHE_SIZE", 8)
    tree = _chain(3)
    assert compile_tree(tree) is compile_tree(tree)
    for level in range(20):
        compile_tree(_chain(level + 4))
    assert len(closure._cache) == 8
    assert compile_tree(tree) is not None


def test_reading_a_missing_input_is_refused() -> None:
    tree = Split(Compare("<", Var(5), Const(0.0)), Leaf(0, Learned()), Leaf(1, Learned()))
    with pytest.raises(IRError, match="x\\[5\\]"):
        compile_tree(tree, 4)
    assert compile_tree(Leaf(3, Action(1)), 4)((0.0,)) == 3


def test_very_deep_tree_is_compiled_without_the_cache() -> None:
    deep: Tree = Leaf(0, Learned())  # deeper than the recursion limit allows hashing
    for level in range(1, 1500):
        test = Compare("<" if level % 2 else ">=", Var(level % 4), Const(level / 1500 - 0.5))
        deep = Split(test, Leaf(level, Learned()), deep)
    policy = compile_tree(deep, 4)
    obs = (0.1, -0.2, 0.3, -0.4)
    leaf = deep
    while isinstance(leaf, Split):  # walk it iteratively: the reference recursion is ours
        test = leaf.test
        assert isinstance(test.left, Var) and isinstance(test.right, Const)
        value, bound = obs[test.left.index], test.right.value
        leaf = leaf.then if (value < bound if test.op == "<" else value >= bound) else leaf.other
    assert policy(obs) == leaf.id


def test_the_cache_tells_a_negative_zero_divisor_from_a_positive_one() -> None:
    """``Const(-0.0) == Const(0.0)``, yet ``1 / -0.0 < 0`` and ``1 / 0.0 > 0``."""
    def tree(zero: float) -> Tree:
        return Split(Compare("<", BinOp("/", Var(0), Const(zero)), Const(0.0)),
                     Leaf(0, Learned()), Leaf(1, Learned()))

    closure.clear_cache()
    positive, negative = tree(0.0), tree(-0.0)
    assert positive == negative  # the trap: equal as values
    obs = (1.0,)
    assert compile_tree(positive, 1)(obs) == interpret(positive, obs).id == 1
    assert compile_tree(negative, 1)(obs) == interpret(negative, obs).id == 0
