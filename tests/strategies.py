"""Hypothesis strategies for random IR, shared by the IR, pass and emitter tests."""

from __future__ import annotations

from hypothesis import strategies as st

from dtcc.ir.nodes import (
    Action,
    BinOp,
    Call,
    Compare,
    Const,
    Expr,
    Leaf,
    Learned,
    Neg,
    Output,
    Slot,
    Split,
    Tree,
    Value,
    Var,
)
from dtcc.ir.walk import number_leaves

FINITE = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
SMALL = st.floats(min_value=-5.0, max_value=5.0, allow_nan=False).map(lambda v: round(v, 3))


def exprs(n_inputs: int = 4, calls: bool = True) -> st.SearchStrategy[Expr]:
    """Random real expressions over ``n_inputs`` variables."""
    base: st.SearchStrategy[Expr] = st.one_of(
        st.builds(Const, SMALL), st.builds(Var, st.integers(0, n_inputs - 1))
    )

    def extend(children: st.SearchStrategy[Expr]) -> st.SearchStrategy[Expr]:
        options: list[st.SearchStrategy[Expr]] = [
            st.builds(BinOp, st.sampled_from(["+", "-", "*", "/"]), children, children),
            st.builds(Neg, children),
        ]
        if calls:
            options.append(st.builds(lambda a: Call("abs", (a,)), children))
            options.append(
                st.builds(lambda f, a, b: Call(f, (a, b)), st.sampled_from(["min", "max"]),
                          children, children)
            )
        return st.one_of(*options)

    return st.recursive(base, extend, max_leaves=6)


def compares(n_inputs: int = 4, calls: bool = True) -> st.SearchStrategy[Compare]:
    """Random comparisons."""
    return st.builds(
        Compare,
        st.sampled_from(["<", "<=", ">", ">=", "==", "!="]),
        exprs(n_inputs, calls),
        exprs(n_inputs, calls),
    )


def outputs(kind: str = "discrete", n: int = 3) -> st.SearchStrategy[Output]:
    """Random leaf outputs of one kind."""
    if kind == "discrete":
        return st.one_of(st.builds(Action, st.integers(0, n - 1)), st.just(Learned()))
    if kind == "classes":
        return st.builds(Action, st.integers(0, n - 1))
    if kind == "continuous":
        return st.builds(Slot, st.integers(0, n - 1))
    return st.builds(Value, SMALL)


def trees(
    n_inputs: int = 4, kind: str = "discrete", n_outputs: int = 3, calls: bool = True,
    max_leaves: int = 12,
) -> st.SearchStrategy[Tree]:
    """Random trees with leaf ids numbered in pre-order."""
    leaf: st.SearchStrategy[Tree] = st.builds(Leaf, st.just(0), outputs(kind, n_outputs))

    def extend(children: st.SearchStrategy[Tree]) -> st.SearchStrategy[Tree]:
        return st.builds(Split, compares(n_inputs, calls), children, children)

    return st.recursive(leaf, extend, max_leaves=max_leaves).map(number_leaves)


def observations(n_inputs: int = 4) -> st.SearchStrategy[tuple[float, ...]]:
    """Observations including NaN and infinities."""
    component = st.one_of(
        SMALL, FINITE, st.sampled_from([0.0, -0.0, float("nan"), float("inf"), float("-inf")])
    )
    return st.tuples(*([component] * n_inputs))
