"""Test-side judgement of the passes' float contract, on top of the reference interpreter.

The contract of ``algebra`` and ``deadcode`` exempts inputs within a few ulps of a threshold:
a rewritten (or proven-over-the-reals) linear test is evaluated in another order, so its
float value may differ from the original's by the rounding of each operation. The
tolerance here is that rounding and nothing more, by standard forward error analysis: an
expression of ``n`` rounded operations is within ``n·u·|e|`` of its real value, where
``u = ulp(1)/2`` and ``|e|`` is the expression evaluated on absolute values (for sums and
products this bounds every intermediate result). Two ulps of ``|e|`` per operation (one for
the operation, one for the rounding of a rewritten weight or threshold) is what the tests
allow; a bare ``x[i] op c`` has no operation, so it is allowed no slack at all.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

from dtcc.ir.interpret import evaluate
from dtcc.ir.nodes import BinOp, Call, Const, Expr, Neg, Tree, Var
from dtcc.ir.walk import splits

ULPS_PER_OPERATION = 2


def examples(n: int) -> int:
    """``n`` hypothesis examples, times ``DTCC_EXAMPLES_SCALE`` (e.g. 50) to hunt for bugs."""
    return n * int(os.environ.get("DTCC_EXAMPLES_SCALE", "1"))


def near_threshold(obs: Sequence[float], *trees: Tree) -> bool:
    """Whether some test of the trees is within rounding distance of its threshold at obs."""
    for tree in trees:
        for split in splits(tree):
            a, b = evaluate(split.test.left, obs), evaluate(split.test.right, obs)
            if a != a or b != b or abs(a - b) == math.inf:
                continue
            if abs(a - b) < tolerance(split.test.left, obs) + tolerance(split.test.right, obs):
                return True
    return False


def tolerance(expr: Expr, obs: Sequence[float]) -> float:
    """How far rounding can move the float value of ``expr`` from its real value at obs."""
    size, operations = _abs_value(expr, obs)
    if operations == 0 or not math.isfinite(size):
        return 0.0 if operations == 0 else math.inf
    return ULPS_PER_OPERATION * (operations + 1) * math.ulp(size)


def _abs_value(expr: Expr, obs: Sequence[float]) -> tuple[float, int]:
    """``|e|`` (the expression on absolute values) and the number of rounded operations."""
    match expr:
        case Const(value=value):
            return abs(value), 0
        case Var(index=index):
            return abs(obs[index]), 0
        case Neg(operand=operand):
            return _abs_value(operand, obs)  # negation is exact
        case BinOp(op=op, left=left, right=right):
            (a, n), (b, m) = _abs_value(left, obs), _abs_value(right, obs)
            if op in ("+", "-"):
                return a + b, n + m + 1
            if op == "*":
                return a * b, n + m + 1
            divisor = abs(evaluate(right, obs))
            return (a / divisor if divisor else math.inf), n + m + 1
        case Call(args=args):
            parts = [_abs_value(arg, obs) for arg in args]
            return max(size for size, _ in parts), sum(count for _, count in parts)
        case _:
            raise TypeError(f"not an expression node: {type(expr).__name__}")
