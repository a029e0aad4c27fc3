"""The arithmetic every target must reproduce exactly, and the one table of the IR's operators.

Python raises on ``x / 0.0`` where C returns an infinity or NaN; evolved trees divide by
zero freely, so the interpreter, the in-process closures and the emitted Python all call
these functions, and the C emitter relies on C99's native IEEE behaviour, which matches.
``fmin``/``fmax`` are written as comparisons (not C's NaN-dropping ``fmin``) so the choice
for NaN operands is the same in every language: ``b if b < a else a``.

``ARITHMETIC`` and ``COMPARISONS`` are the only place an operator's meaning is spelled out:
its Python callable (the reference), its numpy form (whole tables at once), its exact form
(sympy's rationals, for prose), its precedence (every printer) and its words (the rule
sheet). Every stage looks an operator up here instead of matching on its symbol.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

__all__ = [
    "ARITHMETIC",
    "ATOM",
    "COMPARISONS",
    "Arithmetic",
    "Comparison",
    "apply_call",
    "arith",
    "div",
    "fmax",
    "fmin",
]


def div(a: float, b: float) -> float:
    """IEEE division: ``x / ±0`` is ±inf with the sign rule, ``0 / 0`` and NaN give NaN."""
    try:
        return a / b
    except ZeroDivisionError:
        if a != a or a == 0.0:
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)


def fmin(a: float, b: float) -> float:
    """Minimum as ``b if b < a else a`` in every target."""
    return b if b < a else a


def fmax(a: float, b: float) -> float:
    """Maximum as ``b if b > a else a`` in every target."""
    return b if b > a else a


@dataclass(frozen=True, slots=True)
class Arithmetic:
    """One binary arithmetic operator, in every form a stage of dtcc computes or prints it."""

    symbol: str
    precedence: int
    """Binding strength for printers: ``* /`` bind tighter than ``+ -``; atoms are ``ATOM``."""
    apply: Callable[[float, float], float]
    """The reference on doubles (IEEE: ``/`` never raises)."""
    ufunc: np.ufunc
    """The same on numpy arrays (numpy's ``/`` is IEEE already; call under ``errstate``)."""
    exact: Callable[[Any, Any], Any]
    """The same on exact numbers (sympy rationals, fractions): real-number algebra."""
    prose: str
    """How the rule sheet writes it (a true minus sign, a centred dot)."""


@dataclass(frozen=True, slots=True)
class Comparison:
    """One comparison operator: its test on doubles or arrays, and its logical relatives."""

    symbol: str
    apply: Callable[[Any, Any], Any]
    """The test (IEEE: false with NaN, except ``!=``); works on floats and numpy arrays."""
    negated: str
    """The operator of the opposite test (``<`` ↔ ``>=``), for else branches in prose."""
    flipped: str
    """The operator with the operands swapped (``a < b`` ⇔ ``b > a``)."""
    prose: str
    """How the rule sheet writes it (``≤``, ``≠``, ...)."""


ATOM: Final = 3
"""Precedence of constants, variables, calls and negations: never parenthesised as operands."""

ARITHMETIC: Final[Mapping[str, Arithmetic]] = {
    "+": Arithmetic("+", 1, operator.add, np.add, operator.add, "+"),
    "-": Arithmetic("-", 1, operator.sub, np.subtract, operator.sub, "−"),
    "*": Arithmetic("*", 2, operator.mul, np.multiply, operator.mul, "·"),
    "/": Arithmetic("/", 2, div, np.divide, operator.truediv, "/"),
}

COMPARISONS: Final[Mapping[str, Comparison]] = {
    "<": Comparison("<", operator.lt, ">=", ">", "<"),
    "<=": Comparison("<=", operator.le, ">", ">=", "≤"),
    ">": Comparison(">", operator.gt, "<=", "<", ">"),
    ">=": Comparison(">=", operator.ge, "<", "<=", "≥"),
    "==": Comparison("==", operator.eq, "!=", "==", "="),
    "!=": Comparison("!=", operator.ne, "==", "!=", "≠"),
}


def arith(op: str, a: float, b: float) -> float:
    """One arithmetic operation as every target computes it (``/`` is IEEE ``div``)."""
    found = ARITHMETIC.get(op)
    if found is None:
        raise ValueError(f"unknown arithmetic operator {op!r}")
    return found.apply(a, b)


def apply_call(fn: str, args: list[float]) -> float:
    """One of the IR's functions (``abs``, ``min``, ``max``) on evaluated arguments."""
    match fn, args:
        case "abs", [x]:
            return abs(x)
        case "min", [x, y]:
            return fmin(x, y)
        case "max", [x, y]:
            return fmax(x, y)
        case _:
            raise ValueError(f"unknown function {fn!r}/{len(args)}")
