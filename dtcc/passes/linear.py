"""Exact linear forms of IR expressions and conditions, shared by ``algebra`` and ``deadcode``.

A linear form is ``Σ w_i·x_i + c`` with rational ``w_i`` and ``c``. Every IR constant is a
double, and every double is exactly a ``Fraction``, so the forms are exact: two conditions
are equivalent over the reals iff their normalised forms are equal, and the proofs of
``deadcode`` are proofs, not floating-point guesses. Expressions with calls, products of
two non-constant factors or a division by a non-constant are not linear and give ``None``.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Literal, TypeAlias

from dtcc.ir.nodes import BinOp, Call, Compare, Const, Expr, Neg, Var

__all__ = ["Constraint", "Linear", "Relation", "compare_form", "linearize"]

Relation: TypeAlias = Literal["<", "<=", "=="]


@dataclass(frozen=True, slots=True)
class Linear:
    """``Σ coeffs[i]·x_i + const``; ``coeffs`` is sorted by index and never holds a zero."""

    coeffs: tuple[tuple[int, Fraction], ...]
    const: Fraction

    @staticmethod
    def of(coeffs: dict[int, Fraction], const: Fraction) -> Linear:
        """Build a form from a mapping, dropping zero weights (``0·x`` adds nothing over ℝ)."""
        items = tuple(sorted((i, w) for i, w in coeffs.items() if w != 0))
        return Linear(items, const)

    def scale(self, factor: Fraction) -> Linear:
        """The form multiplied by a rational."""
        return Linear.of({i: w * factor for i, w in self.coeffs}, self.const * factor)

    def add(self, other: Linear) -> Linear:
        """The sum of two forms."""
        merged = dict(self.coeffs)
        for i, w in other.coeffs:
            merged[i] = merged.get(i, Fraction(0)) + w
        return Linear.of(merged, self.const + other.const)

    @property
    def is_constant(self) -> bool:
        """True when no variable is left."""
        return not self.coeffs


@dataclass(frozen=True, slots=True)
class Constraint:
    """``form rel 0`` over the reals, the unit the path reasoning of ``deadcode`` stores."""

    form: Linear
    rel: Relation


def linearize(expr: Expr) -> Linear | None:
    """The exact linear form of ``expr``, or ``None`` when it is not linear."""
    match expr:
        case Const(value=value):
            return Linear((), Fraction(value))
        case Var(index=index):
            return Linear(((index, Fraction(1)),), Fraction(0))
        case Neg(operand=operand):
            inner = linearize(operand)
            return None if inner is None else inner.scale(Fraction(-1))
        case BinOp(op=op, left=left, right=right):
            a, b = linearize(left), linearize(right)
            if a is None or b is None:
                return None
            return _combine(op, a, b)
        case Call():
            return None
        case _:
            raise TypeError(f"not an expression node: {type(expr).__name__}")


def _combine(op: str, a: Linear, b: Linear) -> Linear | None:
    match op:
        case "+":
            return a.add(b)
        case "-":
            return a.add(b.scale(Fraction(-1)))
        case "*":
            if a.is_constant:
                return b.scale(a.const)
            if b.is_constant:
                return a.scale(b.const)
            return None
        case "/":
            if b.is_constant and b.const != 0:
                return a.scale(1 / b.const)
            return None
        case _:
            raise ValueError(f"unknown arithmetic operator {op!r}")


def compare_form(test: Compare) -> tuple[Linear, str] | None:
    """``left - right`` as a linear form with the test's operator: ``form op 0``."""
    left, right = linearize(test.left), linearize(test.right)
    if left is None or right is None:
        return None
    return left.add(right.scale(Fraction(-1))), test.op
