"""Local hypothesis strategies: orthogonal and linear trees, and observations near thresholds."""

from __future__ import annotations

import math
from fractions import Fraction

from hypothesis import strategies as st

from dtcc.ir.nodes import (
    Action,
    BinOp,
    Compare,
    Const,
    Expr,
    Leaf,
    Slot,
    Split,
    Tree,
    Value,
    Var,
)
from dtcc.ir.walk import number_leaves, splits
from dtcc.passes.linear import compare_form

OPS = ["<", "<=", ">", ">=", "==", "!="]
ORDERED = ["<", "<=", ">", ">="]
GRID = st.sampled_from([-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0])
FIXED = st.one_of(st.builds(Action, st.integers(0, 1)), st.builds(Slot, st.integers(0, 1)),
                  st.builds(Value, st.sampled_from([0.0, 1.5])))
BOX = [(-1.0, 1.0), (0.0, 2.0), (-math.inf, math.inf)]


def _orthogonal_test(n_inputs: int) -> st.SearchStrategy[Compare]:
    var = st.builds(Var, st.integers(0, n_inputs - 1))
    const = st.builds(Const, GRID)
    return st.one_of(
        st.builds(Compare, st.sampled_from(OPS), var, const),
        st.builds(Compare, st.sampled_from(OPS), const, var),
    )


def _linear_expr(n_inputs: int) -> st.SearchStrategy[Expr]:
    terms = st.lists(st.tuples(st.integers(0, n_inputs - 1), GRID), min_size=1, max_size=3)

    def build(items: list[tuple[int, float]]) -> Expr:
        total: Expr = BinOp("*", Const(items[0][1]), Var(items[0][0]))
        for index, weight in items[1:]:
            total = BinOp("+", total, BinOp("*", Const(weight), Var(index)))
        return total

    return terms.map(build)


def _linear_test(n_inputs: int) -> st.SearchStrategy[Compare]:
    return st.builds(Compare, st.sampled_from(ORDERED), _linear_expr(n_inputs),
                     st.builds(Const, GRID))


def _trees(tests: st.SearchStrategy[Compare], max_leaves: int) -> st.SearchStrategy[Tree]:
    leaf: st.SearchStrategy[Tree] = st.builds(Leaf, st.just(0), FIXED)

    def extend(children: st.SearchStrategy[Tree]) -> st.SearchStrategy[Tree]:
        return st.builds(Split, tests, children, children)

    return st.recursive(leaf, extend, max_leaves=max_leaves).map(number_leaves)


def orthogonal_trees(n_inputs: int = 3, max_leaves: int = 10) -> st.SearchStrategy[Tree]:
    """Trees of `x[i] op c` tests on a coarse grid, so tests repeat and contradict."""
    return _trees(_orthogonal_test(n_inputs), max_leaves)


def linear_trees(n_inputs: int = 3, max_leaves: int = 8) -> st.SearchStrategy[Tree]:
    """Trees of oblique tests `Σ w·x op c` mixed with orthogonal ones, weights on a grid."""
    return _trees(st.one_of(_linear_test(n_inputs), _orthogonal_test(n_inputs)), max_leaves)


def probe_points(tree: Tree, box: list[tuple[float, float]], n_inputs: int = 3) -> list[float]:
    """Per-input values worth probing: thresholds, their neighbours, and bounds."""
    values = {0.0}
    for split in splits(tree):
        for side in (split.test.left, split.test.right):
            if isinstance(side, Const):
                c = side.value
                values.update({c, math.nextafter(c, math.inf), math.nextafter(c, -math.inf)})
    for low, high in box:
        values.update(v for v in (low, high) if math.isfinite(v))
    return sorted(values)


def observations_in(box: list[tuple[float, float]]) -> st.SearchStrategy[tuple[float, ...]]:
    """Finite observations inside the box."""
    parts = [st.floats(min_value=max(lo, -1e3), max_value=min(hi, 1e3), allow_nan=False)
             for lo, hi in box]
    return st.tuples(*parts)


def hyperplane_points(tree: Tree, obs: tuple[float, ...],
                      box: list[tuple[float, float]] | None = None) -> list[tuple[float, ...]]:
    """Observations on and a few ulps either side of each linear test's hyperplane.

    For a test ``Σ w·x + c op 0`` one input with a non-zero weight is solved for exactly
    (rationals), rounded, then moved by 1, 2, 4 … 1024 ulps of the solved value; values
    outside ``box`` are skipped. A float contract of "a few ulps" is decided on these inputs.
    """
    points: list[tuple[float, ...]] = []
    for split in splits(tree):
        found = compare_form(split.test)
        if found is None or found[0].is_constant:
            continue
        form = found[0]
        index, weight = form.coeffs[-1]
        rest = sum((w * Fraction(obs[i]) for i, w in form.coeffs[:-1]), form.const)
        centre = float(-rest / weight)
        for k in (0, 1, 2, 4, 8, 16, 64, 256, 1024):
            for sign in (1, -1):
                value = centre + sign * k * math.ulp(centre)
                low, high = box[index] if box and index < len(box) else (-math.inf, math.inf)
                if low <= value <= high and math.isfinite(value):
                    points.append(tuple(value if i == index else v for i, v in enumerate(obs)))
    return points
