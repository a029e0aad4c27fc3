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
from collections.abc import Callable

from dtcc.ir.interpret import test as evaluate_test
from dtcc.ir.nodes import Action, BinOp, Call, Compare, Const, Expr, Leaf, Neg, Split, Tree, Var
from dtcc.ir.semantics import apply_call, arith
from dtcc.ir.walk import expr_vars, number_leaves
from dtcc.metrics import counts
from dtcc.passes.floats import MAX_KEY, MIN_KEY, first_true, unkey
from dtcc.passes.linear import compare_form

__all__ = ["algebra", "bare_threshold", "canonical", "fold"]

_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}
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
    match right:
        case BinOp(op="*", left=Const(value=c), right=factor) if op == "+" and c < 0:
            # IEEE defines a - b as a + (-b), and (-c)*y is -(c*y) bit for bit.
            return BinOp("-", left, _fold_binop("*", Const(-c), factor))
    return BinOp(op, left, right)  # type: ignore[arg-type]


def canonical(test: Compare) -> Compare | None:
    """A simpler test that decides exactly like ``test`` in floats; ``None`` if none is found.

    A linear test first loses its zero-weight products (``0*x[3]``: exact for finite
    inputs). A test left with one variable read once is monotone in it, so it becomes a bare
    ``x[i] op t`` whose threshold is the float boundary found over every double.
    """
    found = compare_form(test)
    if found is None or found[0].is_constant:
        return None
    dropped = Compare(test.op, fold(_drop_zeros(test.left)), fold(_drop_zeros(test.right)))
    if not any(True for side in (dropped.left, dropped.right) for _ in expr_vars(side)):
        return None  # every variable cancelled: keep the test that still reads them
    exact = bare_threshold(dropped)
    if exact is not None:
        return exact
    return dropped if dropped != test else None


def _drop_zeros(expr: Expr) -> Expr:
    """``0*x[i]`` → ``0.0`` and ``e ± 0`` → ``e`` inside a linear test.

    Over finite doubles ``0*x`` is ``±0`` and adding ``±0`` keeps a value up to the sign of
    a zero; a linear test never divides by a variable, and comparisons do not see the sign
    of zero, so the test decides the same on every finite input.
    """
    match expr:
        case BinOp(op="*", left=Const(value=0.0), right=Var()) | BinOp(
            op="*", left=Var(), right=Const(value=0.0)
        ):
            return Const(0.0)
        case BinOp(op=op, left=left, right=right):
            a, b = _drop_zeros(left), _drop_zeros(right)
            if op in ("+", "-") and b == Const(0.0):
                return a
            if op == "+" and a == Const(0.0):
                return b
            if op == "-" and a == Const(0.0):
                return Neg(b)
            return BinOp(op, a, b)
        case Neg(operand=operand):
            return Neg(_drop_zeros(operand))
        case _:
            return expr


def bare_threshold(test: Compare) -> Compare | None:
    """``x[i] op t`` deciding exactly as ``test`` on every double, for a monotone test.

    ``test`` qualifies when one side is a constant and the other reads one variable once
    through ``+ - * /`` with constant operands and ``-``: rounding is monotone, so such an
    expression is monotone in the variable and the set of doubles passing the test is a ray
    (an interval for ``==``), whose ends a binary search over the doubles finds.
    """
    index = _monotone_var(test)
    if index is None:
        return None
    if isinstance(test.left, Var) and isinstance(test.right, Const):
        return test if test.right.value != 0.0 else Compare(test.op, test.left, Const(0.0))

    def passes(op: str, x: float) -> bool:
        values = [0.0] * (index + 1)
        values[index] = x
        return evaluate_test(Compare(op, test.left, test.right), values)  # type: ignore[arg-type]

    if test.op in ("==", "!="):
        candidate = _point(index, test.op, passes)
    else:
        candidate = _ray(index, test.op, passes)
    if candidate is None:
        return None
    for x in (math.inf, -math.inf, math.nan, 0.0, -0.0):
        if passes(test.op, x) != evaluate_test(candidate, [0.0] * index + [x]):
            return None
    return candidate


def _ray(index: int, op: str, passes: Callable[[str, float], bool]) -> Compare | None:
    low, high = passes(op, unkey(MIN_KEY)), passes(op, unkey(MAX_KEY))
    if low == high:
        return None  # constant on the finite doubles (or not monotone): leave it
    var = Var(index)
    if high:  # an up-set: x >= a
        a = unkey(first_true(lambda k: passes(op, unkey(k)), MIN_KEY, MAX_KEY))
        options = [Compare(">=", var, Const(a))]
        below = math.nextafter(a, -math.inf)
        if math.isfinite(below):
            options.append(Compare(">", var, Const(below)))
    else:  # a down-set: x <= b
        b = unkey(first_true(lambda k: not passes(op, unkey(k)), MIN_KEY, MAX_KEY) - 1)
        options = [Compare("<=", var, Const(b))]
        above = math.nextafter(b, math.inf)
        if math.isfinite(above):
            options.append(Compare("<", var, Const(above)))
    options = [Compare(c.op, var, Const(0.0)) if _value(c) == 0.0 else c for c in options]
    return min(options, key=lambda c: (len(repr(_value(c))), c.op not in (op, _FLIP[op])))


def _point(index: int, op: str, passes: Callable[[str, float], bool]) -> Compare | None:
    """``x == a`` (or ``!=``) when exactly one double ``a`` makes both sides equal."""
    at_least = _ray(index, ">=", passes)
    at_most = _ray(index, "<=", passes)
    if at_least is None or at_most is None:
        return None
    ends = sorted((_edge(at_least), _edge(at_most)))
    if ends[0] != ends[1]:
        return None
    return Compare(op, Var(index), Const(ends[0]))  # type: ignore[arg-type]


def _edge(ray: Compare) -> float:
    """The last double inside a ray ``x op c``."""
    value = _value(ray)
    if ray.op == "<":
        return math.nextafter(value, -math.inf)
    if ray.op == ">":
        return math.nextafter(value, math.inf)
    return value


def _value(test: Compare) -> float:
    assert isinstance(test.right, Const)
    return test.right.value


def _monotone_var(test: Compare) -> int | None:
    """The variable a one-sided, read-once test is monotone in, else ``None``."""
    sides = [test.left, test.right]
    reading = [side for side in sides if any(True for _ in expr_vars(side))]
    if len(reading) != 1 or not all(isinstance(s, Const) for s in sides if s is not reading[0]):
        return None
    found = list(expr_vars(reading[0]))
    if len(found) != 1 or not _read_once(reading[0]):
        return None
    return found[0]


def _read_once(expr: Expr) -> bool:
    """Whether ``expr`` reads its variable once, every other operand being a ``Const``."""
    match expr:
        case Var():
            return True
        case Neg(operand=operand):
            return _read_once(operand)
        case BinOp(op=op, left=left, right=right):
            if isinstance(right, Const) and (op != "/" or right.value != 0.0):
                return _read_once(left)
            if isinstance(left, Const) and op != "/":
                return _read_once(right)
            return False
        case _:
            return False
