"""Deep trees: in memory every IR stage is iterative; at load, the documented limits hold."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable

import pytest

from dtcc.ir import (
    Action,
    Compare,
    Const,
    Leaf,
    Learned,
    Split,
    Tree,
    Var,
    from_json,
    interpret,
    parse,
    to_json,
    to_text,
    typecheck,
)
from dtcc.ir.limits import MAX_SPLIT_DEPTH, DepthError
from dtcc.ir.program import Signature
from dtcc.ir.walk import leaves

DEPTH = 2000
TASK = Signature(("a", "b"), "discrete", 2)


def same(a: Tree, b: Tree) -> bool:
    """Structural equality without recursion (dataclass ``==`` recurses per level)."""
    stack = [(a, b)]
    while stack:
        x, y = stack.pop()
        if isinstance(x, Split) and isinstance(y, Split):
            if x.test != y.test:
                return False
            stack += [(x.then, y.then), (x.other, y.other)]
        elif x != y:
            return False
    return True


def else_chain(depth: int) -> Tree:
    """``if x[0] < 0 then action(1) else if x[0] < 1 then … else leaf``."""
    tree: Tree = Leaf(depth, Learned())
    for i in reversed(range(depth)):
        tree = Split(Compare("<", Var(0), Const(float(i))), Leaf(i, Action(1)), tree)
    return tree


def then_chain(depth: int) -> Tree:
    """``if x[1] > 0 then if x[1] > 1 then … else leaf else leaf``: nested on the left."""
    tree: Tree = Leaf(0, Learned())
    for i in reversed(range(depth)):
        tree = Split(Compare(">", Var(1), Const(float(i))), tree, Leaf(depth - i, Learned()))
    return tree


@pytest.mark.parametrize("build", [else_chain, then_chain])
def test_deep_tree_through_every_stage(build: Callable[[int], Tree]) -> None:
    tree = build(DEPTH)
    assert [leaf.id for leaf in leaves(tree)] == list(range(DEPTH + 1))
    limit = sys.getrecursionlimit()
    for text in (to_text(tree), to_text(tree, indent=True)):
        with pytest.raises(DepthError, match="more than 200 splits"):
            parse(text)
        with pytest.raises(DepthError, match="more than 200 splits"):
            parse(text, TASK)
    with pytest.raises(DepthError, match="more than 200 splits"):
        from_json(to_json(tree))
    typecheck(tree, TASK)
    assert interpret(tree, (1e9, -1e9)).id == DEPTH  # the last leaf of both chains
    assert sys.getrecursionlimit() == limit


def test_deep_interpretation_hand_checked() -> None:
    tree = else_chain(DEPTH)
    assert interpret(tree, (-5.0, 0.0)).id == 0
    assert interpret(tree, (1234.5, 0.0)).id == 1235
    assert interpret(tree, (float("nan"), 0.0)).id == DEPTH
    tree = then_chain(DEPTH)
    assert interpret(tree, (0.0, 1e9)).id == 0
    assert interpret(tree, (0.0, -1.0)).id == DEPTH


def test_realistic_depth_survives_json_text() -> None:
    # At the documented limit, a tree reads back from JSON and from text.
    tree = else_chain(MAX_SPLIT_DEPTH)
    assert same(from_json(json.loads(json.dumps(to_json(tree)))), tree)
    assert same(parse(to_text(tree)), tree)
