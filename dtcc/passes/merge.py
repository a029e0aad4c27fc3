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

from typing import TypeAlias

from dtcc.ir.nodes import (
    BinOp,
    Call,
    Compare,
    Const,
    Expr,
    Leaf,
    Learned,
    Neg,
    Split,
    Tree,
    Value,
    Var,
)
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
    """Equal up to leaf ids and free of learned leaves (whose actions may still differ).

    Compared by ``_key``, not ``==``: dataclass equality says ``0.0 == -0.0``, but a
    regression leaf's sign reaches the output and ``1/(x * -0.0)`` is not ``1/(x * 0.0)``.
    """
    if any(isinstance(leaf.output, Learned) for leaf in leaves(a) + leaves(b)):
        return False
    return _key(a) == _key(b)


Key: TypeAlias = tuple[object, ...]


def _key(node: Tree | Expr | Compare) -> Key:
    """The node as nested tuples, every float by its bits, leaf ids left out."""
    match node:
        case Leaf(output=Value(v=v)):
            return ("value", v.hex())
        case Leaf(output=output):
            return ("leaf", output)
        case Split(test=test, then=then, other=other):
            return ("split", _key(test), _key(then), _key(other))
        case Compare(op=op, left=left, right=right) | BinOp(op=op, left=left, right=right):
            return (type(node).__name__, op, _key(left), _key(right))
        case Const(value=value):
            return ("const", value.hex())
        case Var(index=index):
            return ("var", index)
        case Neg(operand=operand):
            return ("neg", _key(operand))
        case Call(fn=fn, args=args):
            return ("call", fn, *(_key(arg) for arg in args))
        case _:
            raise TypeError(f"not an IR node: {type(node).__name__}")
