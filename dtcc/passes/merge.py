"""Merge splits whose two sides decide identically (the thesis' simplification, last step).

The thesis replaces "nodes whose leaves correspond to the same action" with one leaf, and
repeats until no such node is left. Here a split is replaced by one side when both sides
are the same tree up to leaf ids and contain only fixed outputs (``Action``, ``Slot``,
``Value``). Two ``Learned()`` leaves are never merged: Q-learning may give them different
actions, and the merged leaf would lose one of the two learned Q-rows.

One bottom-up rebuild reaches the fixed point: children are merged before their parent is
compared, so a parent whose sides become equal only after merging is merged too.
"""

from __future__ import annotations

from dtcc.ir.nodes import Leaf, Learned, Split, Tree
from dtcc.ir.walk import leaves, number_leaves

__all__ = ["merge"]


def merge(tree: Tree) -> Tree:
    """Replace every split whose two sides decide identically by one side; renumber leaves."""
    return number_leaves(_merge(tree))


def _merge(node: Tree) -> Tree:
    match node:
        case Leaf():
            return node
        case Split(test=test, then=then, other=other):
            new_then, new_other = _merge(then), _merge(other)
            if _same_decision(new_then, new_other):
                return new_then
            return Split(test, new_then, new_other)
        case _:
            raise TypeError(f"not a tree node: {type(node).__name__}")


def _same_decision(a: Tree, b: Tree) -> bool:
    """Equal up to leaf ids and free of learned leaves (whose actions may still differ)."""
    if any(isinstance(leaf.output, Learned) for leaf in leaves(a) + leaves(b)):
        return False
    return _anonymous(a) == _anonymous(b)


def _anonymous(node: Tree) -> Tree:
    """The tree with every leaf id set to 0, so equality ignores numbering."""
    match node:
        case Leaf(output=output):
            return Leaf(0, output)
        case Split(test=test, then=then, other=other):
            return Split(test, _anonymous(then), _anonymous(other))
        case _:
            raise TypeError(f"not a tree node: {type(node).__name__}")
