"""Random programs with hostile constants and the adversarial inputs that broke the passes once.

The constants are the ones an independent differential test used to show real-number
reasoning unsound in doubles: magnitudes that overflow (1e308), cancel (2**53), do not
round-trip (0.1·10 == 1), signed zeros and subnormals. The inputs are each threshold ± 1
ulp (the float boundary of every one-variable test, found over all doubles), the ends of
the bounds, huge magnitudes and both zeros.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence

import numpy as np

from dtcc.ir.interpret import interpret
from dtcc.ir.nodes import (
    Action,
    BinOp,
    Compare,
    Const,
    Expr,
    Leaf,
    Neg,
    Output,
    Split,
    Tree,
    Value,
    Var,
)
from dtcc.ir.walk import expr_vars, number_leaves, splits
from dtcc.passes import algebra, deadcode, merge
from dtcc.passes.algebra import bare_threshold, fold

HOSTILE = [1e308, -1e308, 2.0**53, -(2.0**53), 0.1, 10.0, 1.0, 0.0, -0.0, 5e-324, 1e-300,
           0.3, 3.0, 1 / 3, 4.0, 0.5, -2.0, 0.07, -1.2, 2.4, 1e16, 3.4028234663852886e38]
OPS = ("<", "<=", ">", ">=", "==", "!=")
Box = Sequence[tuple[float, float]]


def _const(rng: np.random.Generator) -> Const:
    if rng.random() < 0.7:
        return Const(float(rng.choice(HOSTILE)))
    return Const(float(rng.normal() * 10.0 ** rng.integers(-3, 4)))


def _expr(rng: np.random.Generator, n: int, depth: int) -> Expr:
    roll = rng.random()
    if depth == 0 or roll < 0.25:
        return Var(int(rng.integers(n))) if rng.random() < 0.6 else _const(rng)
    if roll < 0.35:
        return Neg(_expr(rng, n, depth - 1))
    op = str(rng.choice(["+", "-", "*", "/"]))
    left = _expr(rng, n, depth - 1)
    right = _const(rng) if op in ("*", "/") and rng.random() < 0.8 else _expr(rng, n, depth - 1)
    if rng.random() < 0.5 and op in ("+", "*"):
        left, right = right, left
    return BinOp(op, left, right)  # type: ignore[arg-type]


def _test(rng: np.random.Generator, n: int) -> Compare:
    left = _expr(rng, n, int(rng.integers(0, 4)))
    right = _const(rng) if rng.random() < 0.7 else _expr(rng, n, 1)
    return Compare(str(rng.choice(OPS)), left, right)  # type: ignore[arg-type]


def _output(rng: np.random.Generator, regression: bool) -> Output:
    if regression:
        return Value(float(rng.choice([0.0, -0.0, 1.5, -1.5])))
    return Action(int(rng.integers(3)))


def random_tree(rng: np.random.Generator, n: int, splits_left: int, regression: bool) -> Tree:
    """A random tree of about ``splits_left`` splits over ``n`` inputs."""
    if splits_left <= 0:
        return Leaf(0, _output(rng, regression))
    test = _test(rng, n)
    share = int(rng.integers(0, splits_left))
    then = random_tree(rng, n, share, regression)
    other = random_tree(rng, n, splits_left - 1 - share, regression)
    return number_leaves(Split(test, then, other))


def proven(tree: Tree, box: Box | None) -> Tree:
    """The proven pipeline of ``dtcc simplify --proof-only``."""
    return merge(deadcode(algebra(tree), box))


def _clip(value: float, low: float, high: float) -> float:
    return min(max(value, low), high)


def _boundaries(tree: Tree, n: int) -> Iterator[tuple[int, float]]:
    """(input, value) at the float boundary of every one-variable test, and its constants."""
    for split in splits(tree):
        test = Compare(split.test.op, fold(split.test.left), fold(split.test.right))
        used = set(expr_vars(test.left)) | set(expr_vars(test.right))
        bare = bare_threshold(test)
        if bare is not None and isinstance(bare.right, Const):
            yield int(next(iter(used))), bare.right.value
        for side in (test.left, test.right):
            if isinstance(side, Const) and used:
                for index in used:
                    yield index, side.value


def adversarial(tree: Tree, n: int, box: Box, rng: np.random.Generator,
                count: int) -> list[tuple[float, ...]]:
    """Observations in ``box``: boundaries ± 1 ulp, bound ends, huge values, signed zeros."""
    pool: list[list[float]] = [[0.0, -0.0, 5e-324, -5e-324] for _ in range(n)]
    for index, (low, high) in enumerate(box):
        pool[index] += [low, high, math.nextafter(low, math.inf), math.nextafter(high, -math.inf)]
    for index, value in _boundaries(tree, n):
        if index < n:
            pool[index] += [value, math.nextafter(value, math.inf),
                            math.nextafter(value, -math.inf), -value]
    out: list[tuple[float, ...]] = []
    for _ in range(count):
        row = []
        for index in range(n):
            low, high = box[index]
            if rng.random() < 0.8:
                value = float(rng.choice(pool[index]))
            else:
                value = float(rng.uniform(max(low, -1e3), min(high, 1e3)))
            row.append(_clip(value, low, high))
        out.append(tuple(row))
    return out


def decision(tree: Tree, obs: Sequence[float]) -> tuple[str, str]:
    """What the tree answers, with a regression value's sign of zero kept."""
    output = interpret(tree, obs).output
    if isinstance(output, Value):
        return ("value", output.v.hex())
    return ("output", repr(output))
