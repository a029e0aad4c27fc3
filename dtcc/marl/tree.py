"""A decision tree flattened for the training loop: rows walked without recursion.

The IR tree stays the reference (``dtcc.ir.interpret``); this form only makes the per-step
walk of 12 agents cheap. A test ``x[i] OP c`` (Table 6.4's grammar) becomes a row read
directly; any other test keeps its IR node and is decided by the interpreter's ``evaluate``,
so every grammar works, only slower.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from dtcc.ir.interpret import evaluate
from dtcc.ir.nodes import Compare, Const, Leaf, Split, Tree, Var
from dtcc.ir.semantics import COMPARISONS

__all__ = ["FlatTree"]


Row = list[object]
"""``[leaf id]`` for a leaf; ``[i, c, op, then, other, test]`` for a split."""


class FlatTree:
    """``leaf(x)`` gives the id of the leaf an input row reaches."""

    __slots__ = ("n_leaves", "_rows")

    def __init__(self, tree: Tree) -> None:
        self._rows: list[Row] = []
        self.n_leaves = 0
        stack: list[tuple[Tree, int, int]] = [(tree, -1, 0)]
        while stack:  # pre-order; each child's row index is patched into its parent
            node, parent, side = stack.pop()
            if parent >= 0:
                self._rows[parent][3 + side] = len(self._rows)
            index = len(self._rows)
            match node:
                case Leaf(id=leaf_id):
                    self._rows.append([leaf_id])
                    self.n_leaves = max(self.n_leaves, leaf_id + 1)
                case Split(test=test, then=then, other=other):
                    self._rows.append(_split(test))
                    stack.append((other, index, 1))
                    stack.append((then, index, 0))
                case _:
                    raise TypeError(f"not a tree node: {type(node).__name__}")

    def leaf(self, x: Sequence[float]) -> int:
        """The leaf id reached by the input row ``x`` (the tree's inputs, after features)."""
        rows = self._rows
        row = rows[0]
        while len(row) > 1:
            test = row[5]
            if test is None:
                yes = row[2](x[row[0]], row[1])  # type: ignore[operator,index]
            else:
                yes = _decide(test, x)  # type: ignore[arg-type]
            row = rows[row[3] if yes else row[4]]  # type: ignore[index]
        return row[0]  # type: ignore[return-value]


def _split(test: Compare) -> Row:
    if isinstance(test.left, Var) and isinstance(test.right, Const):
        return [test.left.index, test.right.value, COMPARISONS[test.op].apply, -1, -1, None]
    return [0, 0.0, None, -1, -1, test]


def _decide(test: Compare, x: Sequence[float]) -> bool:
    return bool(COMPARISONS[test.op].apply(evaluate(test.left, x), evaluate(test.right, x)))
