"""Evaluate an IR tree on a whole table at once: numpy over rows, a walk over nodes.

The fitness of one tree needs its decision on every training row; a Python loop per row
would dominate the search. Here each split's test is computed with numpy on the rows that
reach it, so the cost is one array expression per node, whatever the number of rows.

The semantics are the reference interpreter's (``dtcc.ir.interpret``), bit for bit: IEEE
doubles throughout (numpy's ``/`` already gives ±inf and NaN where the interpreter's ``div``
does), comparisons false on NaN (except ``!=``), ``min``/``max`` as ``b if b < a else a``
and ``b if b > a else a``, and min-max scaling as ``(x - low) / (high - low)``. Phenotype
text is never executed: the walk reads the typed IR.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import IRError
from dtcc.ir.features import stage_for
from dtcc.ir.nodes import (
    Action,
    BinOp,
    Call,
    Compare,
    Const,
    Expr,
    Leaf,
    Neg,
    Split,
    Tree,
    Value,
    Var,
)
from dtcc.ir.program import Program
from dtcc.ir.semantics import ARITHMETIC, COMPARISONS
from dtcc.ir.walk import leaves

__all__ = ["compare", "evaluate", "leaf_ids", "predict", "program_leaf_ids"]

Floats = NDArray[np.float64]
Ints = NDArray[np.int64]
Column = Callable[[int], Floats]


def evaluate(expr: Expr, column: Column, n: int) -> Floats:
    """The value of ``expr`` on ``n`` rows; ``column(i)`` gives input ``i`` on those rows."""
    match expr:
        case Const(value=value):
            return np.full(n, value, dtype=np.float64)
        case Var(index=index):
            return column(index)
        case Neg(operand=operand):
            return -evaluate(operand, column, n)
        case BinOp(op=op, left=left, right=right):
            a, b = evaluate(left, column, n), evaluate(right, column, n)
            return _arith(op, a, b)
        case Call(fn="abs", args=(arg,)):
            return np.abs(evaluate(arg, column, n))
        case Call(fn="min", args=(first, second)):
            a, b = evaluate(first, column, n), evaluate(second, column, n)
            return np.where(b < a, b, a)
        case Call(fn="max", args=(first, second)):
            a, b = evaluate(first, column, n), evaluate(second, column, n)
            return np.where(b > a, b, a)
        case _:
            raise IRError(f"not an expression node: {type(expr).__name__}")


def _arith(op: str, a: Floats, b: Floats) -> Floats:
    found = ARITHMETIC.get(op)
    if found is None:
        raise IRError(f"unknown arithmetic operator {op!r}")
    with np.errstate(all="ignore"):
        result: Floats = found.ufunc(a, b)
    return result


def compare(test: Compare, column: Column, n: int) -> NDArray[np.bool_]:
    """The truth of ``test`` on ``n`` rows (IEEE: false with NaN, except ``!=``)."""
    found = COMPARISONS.get(test.op)
    if found is None:
        raise IRError(f"unknown comparison operator {test.op!r}")
    a, b = evaluate(test.left, column, n), evaluate(test.right, column, n)
    truth: NDArray[np.bool_] = found.apply(a, b)
    return truth


def leaf_ids(tree: Tree, x: Floats) -> Ints:
    """The id of the leaf that fires for every row of ``x`` (the tree's inputs, scaled).

    Raises:
        IRError: The tree reads a column ``x`` does not have.
    """
    rows_total, width = x.shape
    out = np.full(rows_total, -1, dtype=np.int64)
    stack: list[tuple[Tree, Ints]] = [(tree, np.arange(rows_total, dtype=np.int64))]
    while stack:
        node, rows = stack.pop()
        match node:
            case Leaf(id=leaf_id):
                out[rows] = leaf_id
            case Split(test=test, then=then, other=other):
                if rows.size == 0:
                    continue
                mask = compare(test, _columns(x, rows, width), rows.size)
                stack.append((other, rows[~mask]))
                stack.append((then, rows[mask]))
            case _:
                raise IRError(f"not a tree node: {type(node).__name__}")
    return out


def _columns(x: Floats, rows: Ints, width: int) -> Column:
    def column(index: int) -> Floats:
        if index >= width:
            raise IRError(f"the tree reads x[{index}] but the table has {width} columns")
        values: Floats = x[rows, index]
        return values

    return column


def program_leaf_ids(program: Program, raw: Floats) -> Ints:
    """Leaf ids for raw feature rows, through the program's registered feature stage."""
    stage = stage_for(program.features.kind, program.inputs)
    return leaf_ids(program.tree, stage.vector(program.inputs, raw))


def predict(tree: Tree, ids: Ints) -> Floats:
    """Leaf outputs for leaf ids: the class index (as a float) or the regression value.

    Raises:
        IRError: A leaf that is not a class label or a value (e.g. still ``Learned()``).
    """
    found = leaves(tree)
    table = np.zeros(max(leaf.id for leaf in found) + 1, dtype=np.float64)
    for leaf in found:
        match leaf.output:
            case Action(k=k):
                table[leaf.id] = float(k)
            case Value(v=v):
                table[leaf.id] = v
            case _:
                raise IRError(f"leaf {leaf.id}: {type(leaf.output).__name__} is not a class "
                              "label or a value")
    answers: Floats = table[ids]
    return answers
