"""Algebraic clean-up of conditions: fold constants, drop ``*1`` and zero terms, canonical form.

Two steps per condition, each kept only when it does not raise M (eq. 3.4):

1. **Float-exact folding** of every expression: ``Const op Const`` is computed with the same
   IEEE operation the targets would run (so the fold is bit-identical to run time),
   ``e*1``, ``1*e``, ``e/1``, ``e-0``, ``-(-e)`` become ``e`` (exact in IEEE for every ``e``,
   NaN and ±0 included). ``e+0`` is *not* dropped: ``-0.0 + 0.0`` is ``+0.0``.
2. **Canonical linear form** of a linear condition, computed exactly over the rationals
   (every double is a ``Fraction``; the exact arithmetic plays the role sympy's Rational
   would, without sympy's ``Float`` round-trip pitfalls and at a fraction of the cost):
   ``w0*x[i] + w1*x[j] + … op c`` with variables in index order, zero weights dropped and
   the constant on the right. A one-variable condition is divided by its weight
   (``2*x[0] < 1`` and ``x[0] < 0.5`` both become ``x[0] < 0.5``; a negative weight flips the
   operator, ``-x[0] < 1`` becomes ``x[0] > -1.0``); multi-variable conditions keep their
   weights (no rescaling, so the evolved weights a reviewer sees stay the same), hence
   ``x[0] + x[1] < 1`` and ``2*x[0] + 2*x[1] < 2`` stay different.

Contract:

- Decision-preserving on finite inputs except within a few ulps of a threshold: the
  rewritten condition is evaluated in a different order than the original. One-variable
  results are exact with respect to the original's *real* value: the threshold is rounded
  in the direction that keeps ``x < c`` ⇔ ``x < fl(c)`` for every double ``x``.
- NaN: no condition is ever negated (``a < b`` never becomes ``not (a >= b)``), so a NaN in a
  variable the rewritten condition reads still sends the input ``else``. A condition whose
  variables all cancel (``x[0] - x[0] < 1``) is kept as written, so an all-NaN observation
  still goes ``else`` everywhere. The one documented difference: a variable whose terms have
  weight exactly 0 or cancel (``0*x[3]``, ``x[1] - x[1]`` next to other variables) is no
  longer read, so a NaN or ±inf in it alone no longer forces ``else`` (the thesis' oblique
  grammars produce such weights; inputs inside the task's bounds are finite).
- Non-linear conditions and those with calls are only folded, never rearranged.
"""

from __future__ import annotations

import math
from fractions import Fraction

from dtcc.ir.nodes import Action, BinOp, Call, Compare, Const, Expr, Leaf, Neg, Split, Tree, Var
from dtcc.ir.semantics import apply_call, arith
from dtcc.ir.walk import number_leaves
from dtcc.metrics import counts
from dtcc.passes.linear import Linear, compare_form

__all__ = ["algebra", "canonical", "fold"]

_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}
# Round the right-hand constant up for < and >=, down for <= and >, so that for every double
# x the float test agrees with the exact one: x < q  <=>  x < ceil(q), x <= q <=> x <= floor(q).
_ROUND_UP = {"<": True, ">=": True, "<=": False, ">": False}
_PROBE = Leaf(0, Action(0))


def algebra(tree: Tree) -> Tree:
    """Fold and canonicalise every condition of the tree; leaf ids are renumbered."""
    return number_leaves(_tree(tree))


def _tree(node: Tree) -> Tree:
    match node:
        case Leaf():
            return node
        case Split(test=test, then=then, other=other):
            return Split(_condition(test), _tree(then), _tree(other))
        case _:
            raise TypeError(f"not a tree node: {type(node).__name__}")


def _cost(test: Compare) -> float:
    """M of the test where it sits: under an if-then-else, which makes it composed."""
    return counts(Split(test, _PROBE, _PROBE)).m


def _condition(test: Compare) -> Compare:
    best = test
    folded = Compare(test.op, fold(test.left), fold(test.right))
    if _cost(folded) <= _cost(best):
        best = folded
    candidate = canonical(folded)
    if candidate is not None and _cost(candidate) <= _cost(best):
        best = candidate
    return best


def fold(expr: Expr) -> Expr:
    """Fold constant subexpressions and IEEE-exact identities, bottom-up."""
    match expr:
        case Const() | Var():
            return expr
        case Neg(operand=operand):
            inner = fold(operand)
            match inner:
                case Const(value=value):
                    return Const(-value)
                case Neg(operand=twice):
                    return twice
                case _:
                    return Neg(inner)
        case BinOp(op=op, left=left, right=right):
            return _fold_binop(op, fold(left), fold(right))
        case Call(fn=fn, args=args):
            new_args = tuple(fold(arg) for arg in args)
            if all(isinstance(arg, Const) for arg in new_args):
                value = apply_call(fn, [arg.value for arg in new_args if isinstance(arg, Const)])
                if math.isfinite(value):
                    return Const(value)
            return Call(fn, new_args)
        case _:
            raise TypeError(f"not an expression node: {type(expr).__name__}")


def _fold_binop(op: str, left: Expr, right: Expr) -> Expr:
    if isinstance(left, Const) and isinstance(right, Const):
        value = arith(op, left.value, right.value)
        if math.isfinite(value):
            return Const(value)
    one, zero = Const(1.0), Const(0.0)
    if op in ("*", "/") and right == one:
        return left
    if op == "*" and left == one:
        return right
    if op == "-" and right == zero and not math.copysign(1.0, right.value) < 0:
        return left
    return BinOp(op, left, right)  # type: ignore[arg-type]


def canonical(test: Compare) -> Compare | None:
    """``Σ w_i·x_i op c`` for a linear condition with variables left; ``None`` otherwise."""
    found = compare_form(test)
    if found is None or found[0].is_constant:
        return None
    form, op = found
    if len(form.coeffs) == 1:
        ((index, weight),) = form.coeffs
        op = op if weight > 0 else _FLIP[op]
        form = form.scale(1 / weight)
    threshold = _threshold(-form.const, op)
    weights = [_double(w) for _, w in form.coeffs]
    if threshold is None or not all(w != 0.0 and math.isfinite(w) for w in weights):
        return None
    return Compare(op, _weighted_sum(form), Const(threshold))  # type: ignore[arg-type]


def _double(value: Fraction) -> float:
    """The nearest double, or NaN when the rational is out of range."""
    try:
        return float(value)
    except OverflowError:
        return math.nan


def _threshold(value: Fraction, op: str) -> float | None:
    """The double that makes the float test agree with the exact one (None if impossible)."""
    try:
        nearest = float(value)
    except OverflowError:
        return None
    exact = Fraction(nearest) == value
    if op in ("==", "!=") and not exact:
        return None
    if not exact and _ROUND_UP[op] and Fraction(nearest) < value:
        nearest = math.nextafter(nearest, math.inf)
    if not exact and not _ROUND_UP[op] and Fraction(nearest) > value:
        nearest = math.nextafter(nearest, -math.inf)
    return nearest if math.isfinite(nearest) else None


def _weighted_sum(form: Linear) -> Expr:
    """``w0*x[i] ± |w1|*x[j] …`` left to right; weight 1 is the bare variable."""
    total: Expr | None = None
    for index, weight in form.coeffs:
        w = float(weight)
        if total is None:
            total = _term(w, index) if w != -1.0 else Neg(Var(index))
        else:
            total = BinOp("+" if w > 0 else "-", total, _term(abs(w), index))
    if total is None:
        raise ValueError("a canonical form needs a variable")
    return total


def _term(weight: float, index: int) -> Expr:
    return Var(index) if weight == 1.0 else BinOp("*", Const(weight), Var(index))
