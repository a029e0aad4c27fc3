"""An IR tree as flat arrays a numba kernel walks: a branch table plus a little bytecode.

Compiling each evolved tree with numba would cost a tenth of a second per tree, more than
its whole evaluation, so trees are *lowered* instead: one row per split (``then`` and
``other`` children, ``~id`` for a leaf) and, per test, a post-order instruction list over
the inputs and constants. A test of the form ``x[i] <op> c`` (every orthogonal grammar's)
skips the bytecode. The stack machine evaluates exactly the IR's expression tree, operand
by operand, so every double is the one the Python closure and the emitted code compute.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from dtcc.ir.nodes import BinOp, Call, Compare, Const, Expr, Leaf, Neg, Tree, Var

__all__ = ["CMP_CODES", "OPCODES", "FlatTree", "lower", "lower_test"]

OPCODES: Final = {"var": 0, "const": 1, "+": 2, "-": 3, "*": 4, "/": 5, "neg": 6, "abs": 7,
                  "min": 8, "max": 9}
CMP_CODES: Final = {"<": 0, "<=": 1, ">": 2, ">=": 3, "==": 4, "!=": 5}
SIMPLE: Final = 1
"""Row kind of a ``x[i] <op> c`` test; 0 runs the row's bytecode."""
LINEAR: Final = 2
"""Row kind of a lowered ``dot([w0, …]) <op> c`` test: weights ``consts[start:end]``."""
# Columns of FlatTree.nodes.
KIND, VAR, CMP, START, END, THEN, OTHER = range(7)


@dataclass(frozen=True)
class FlatTree:
    """A lowered tree, row 0 being the root split (``dtcc.ir.walk.splits`` is pre-order).

    ``root`` is 0, or ``~id`` when the whole tree is one leaf.
    """

    root: int
    nodes: np.ndarray[Any, Any]
    """int64 (splits, 7): kind, var, comparison, code start, code end, then, other."""
    values: np.ndarray[Any, Any]
    """float64 (splits,): the constant of a simple test."""
    code: np.ndarray[Any, Any]
    """int64 (instructions, 2): opcode and argument (input index or constant index)."""
    consts: np.ndarray[Any, Any]
    """float64 constants of the bytecode."""
    stack: int
    """The deepest operand stack any test needs."""
    leaves: tuple[Leaf, ...]
    """The tree's leaves in pre-order (as ``dtcc.ir.walk.leaves``)."""


class _Assembler:
    def __init__(self) -> None:
        self.code: list[tuple[int, int]] = []
        self.consts: list[float] = []

    def expr(self, node: Expr) -> int:
        """Append the post-order code of ``node``; returns the stack depth it needs."""
        match node:
            case Var(index=index):
                self.code.append((OPCODES["var"], index))
                return 1
            case Const(value=value):
                self.consts.append(float(value))
                self.code.append((OPCODES["const"], len(self.consts) - 1))
                return 1
            case Neg(operand=operand):
                need = self.expr(operand)
                self.code.append((OPCODES["neg"], 0))
                return need
            case Call(fn=fn, args=args):
                return self._apply(fn, args)
            case BinOp(op=op, left=left, right=right):
                return self._apply(op, (left, right))
            case _:
                raise TypeError(f"not an expression node: {type(node).__name__}")

    def _apply(self, op: str, args: tuple[Expr, ...]) -> int:
        need = max(self.expr(arg) + i for i, arg in enumerate(args))
        self.code.append((OPCODES[op], 0))
        return need


def dot_weights(expr: Expr) -> list[float] | None:
    """The weights of ``dtcc.ir.parse.lower_dot``'s left fold ``((w0*x0 + w1*x1) + …)``.

    The kernel evaluates such a sum in the same order (``s = w0*x0``, then ``s + wi*xi``),
    so the doubles are the bytecode's; any other shape returns None.
    """
    weights: list[float] = []
    node = expr
    while isinstance(node, BinOp) and node.op == "+":
        term = node.right
        if not (isinstance(term, BinOp) and term.op == "*" and isinstance(term.left, Const)
                and isinstance(term.right, Var)):
            return None
        weights.append(float(term.left.value))
        node = node.left
    if not (isinstance(node, BinOp) and node.op == "*" and isinstance(node.left, Const)
            and isinstance(node.right, Var) and node.right.index == 0):
        return None
    weights.append(float(node.left.value))
    weights.reverse()
    return weights if _in_order(expr, len(weights)) else None


def _in_order(expr: Expr, n: int) -> bool:
    """Whether the fold's terms read ``x[0] … x[n-1]`` in order."""
    node, index = expr, n - 1
    while isinstance(node, BinOp) and node.op == "+":
        term = node.right
        if not isinstance(term, BinOp) or term.right != Var(index):
            return False
        node, index = node.left, index - 1
    return index == 0


def _row(test: Compare, assembler: _Assembler) -> tuple[list[int], float, int]:
    """A split's row (children filled in later), its simple constant and its stack need."""
    cmp = CMP_CODES[test.op]
    if isinstance(test.left, Var) and isinstance(test.right, Const):
        return [SIMPLE, test.left.index, cmp, 0, 0, 0, 0], float(test.right.value), 0
    weights = dot_weights(test.left) if isinstance(test.right, Const) else None
    if weights is not None:
        start = len(assembler.consts)
        assembler.consts.extend(weights)
        row = [LINEAR, 0, cmp, start, len(assembler.consts), 0, 0]
        return row, float(test.right.value), 0  # type: ignore[union-attr]
    start = len(assembler.code)
    need = max(assembler.expr(test.left), assembler.expr(test.right) + 1)
    return [0, 0, cmp, start, len(assembler.code), 0, 0], 0.0, need


def lower_test(test: Compare) -> tuple[list[int], float, int, list[tuple[int, int]],
                                       list[float]]:
    """One test as ``lower`` writes it into a tree whose code and constants start at 0.

    The row's first five columns, its simple constant, its stack need, and its own code
    and constants; a tree's arrays are these, test after test in pre-order, with code
    positions, constant positions and ``const`` arguments shifted by what precedes.
    """
    assembler = _Assembler()
    row, value, need = _row(test, assembler)
    return row[:END + 1], value, need, assembler.code, assembler.consts


def lower(tree: Tree) -> FlatTree:
    """The flat form of a tree (leaf ids are kept: they index the Q-table rows).

    One pre-order pass: a split's row number is the order it is reached in, and its parent
    learns it then (``dtcc.ir.walk.splits`` gives the same order). It runs for every new
    individual, so it builds flat lists and makes each array once.
    """
    if isinstance(tree, Leaf):
        return FlatTree(~tree.id, np.zeros((0, 7), np.int64), np.zeros(0), np.zeros((0, 2),
                        np.int64), np.zeros(0), 1, (tree,))
    assembler = _Assembler()
    rows: list[int] = []
    values: list[float] = []
    found: list[Leaf] = []
    stack = 2
    todo: list[tuple[Tree, int]] = [(tree, -1)]  # (node, the parent row cell pointing at it)
    while todo:
        node, cell = todo.pop()
        if node.__class__ is Leaf:
            found.append(node)  # type: ignore[arg-type]
            rows[cell] = ~node.id  # type: ignore[union-attr]
            continue
        if cell >= 0:
            rows[cell] = len(rows) // 7
        row, value, need = _row(node.test, assembler)  # type: ignore[union-attr]
        rows += row
        values.append(value)
        stack = max(stack, need)
        todo.append((node.other, len(rows) - 7 + OTHER))  # type: ignore[union-attr]
        todo.append((node.then, len(rows) - 7 + THEN))  # type: ignore[union-attr]
    code = np.array(assembler.code, dtype=np.int64).reshape(-1, 2)
    return FlatTree(0, np.array(rows, dtype=np.int64).reshape(-1, 7),
                    np.array(values, dtype=np.float64), code,
                    np.array(assembler.consts, dtype=np.float64), stack, tuple(found))
