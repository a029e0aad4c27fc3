"""A decision tree flattened for the training loop: rows walked without recursion.

The IR tree stays the reference (``dtcc.ir.interpret``); this form only makes the per-step
walk of 12 agents cheap. A test ``x[i] OP c`` (Table 6.4's grammar) becomes a row read
directly; any other test keeps its IR node and is decided by the interpreter's ``evaluate``,
so every grammar works, only slower.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from dtcc.ir.interpret import evaluate
from dtcc.ir.nodes import Compare, Const, Leaf, Split, Tree, Var
from dtcc.ir.semantics import COMPARISONS

__all__ = ["FlatTree"]

Row = tuple[int, float, Callable[[Any, Any], Any] | None, int, int, Compare | None, int]
"""``(input, constant, test, then row, else row, other test, leaf id)``; leaf id -1: split."""


class FlatTree:
    """``leaf(x)`` gives the id of the leaf an input row reaches."""

    __slots__ = ("n_leaves", "_rows")

    def __init__(self, tree: Tree) -> None:
        rows: list[list[Any]] = []
        self.n_leaves = 0
        stack: list[tuple[Tree, int, int]] = [(tree, -1, 0)]
        while stack:  # pre-order; each child's row index is patched into its parent
            node, parent, side = stack.pop()
            if parent >= 0:
                rows[parent][3 + side] = len(rows)
            index = len(rows)
            match node:
                case Leaf(id=leaf_id):
                    rows.append([0, 0.0, None, -1, -1, None, leaf_id])
                    self.n_leaves = max(self.n_leaves, leaf_id + 1)
                case Split(test=test, then=then, other=other):
                    rows.append(_split(test))
                    stack.append((other, index, 1))
                    stack.append((then, index, 0))
                case _:
                    raise TypeError(f"not a tree node: {type(node).__name__}")
        self._rows: list[Row] = [tuple(r) for r in rows]  # type: ignore[misc]

    def leaf(self, x: Sequence[float]) -> int:
        """The leaf id reached by the input row ``x`` (the tree's inputs, after features)."""
        rows = self._rows
        row = rows[0]
        while row[6] < 0:
            test, other = row[2], row[5]
            yes = test(x[row[0]], row[1]) if test is not None else _decide(other, x)
            row = rows[row[3] if yes else row[4]]
        return row[6]


def _split(test: Compare) -> list[Any]:
    if isinstance(test.left, Var) and isinstance(test.right, Const):
        return [test.left.index, test.right.value, COMPARISONS[test.op].apply, -1, -1, None, -1]
    return [0, 0.0, None, -1, -1, test, -1]


def _decide(test: Compare | None, x: Sequence[float]) -> bool:
    assert test is not None
    return bool(COMPARISONS[test.op].apply(evaluate(test.left, x), evaluate(test.right, x)))
