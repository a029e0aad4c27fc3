"""The arithmetic every target must reproduce exactly: IEEE-754 doubles, no exceptions.

Python raises on ``x / 0.0`` where C returns an infinity or NaN; evolved trees divide by
zero freely, so the interpreter, the in-process closures and the emitted Python all call
these functions, and the C emitter relies on C99's native IEEE behaviour, which matches.
``fmin``/``fmax`` are written as comparisons (not C's NaN-dropping ``fmin``) so the choice
for NaN operands is the same in every language: ``b if b < a else a``.
"""

from __future__ import annotations

import math

__all__ = ["apply_call", "arith", "div", "fmax", "fmin"]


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


def arith(op: str, a: float, b: float) -> float:
    """One arithmetic operation as every target computes it (``/`` is IEEE ``div``)."""
    match op:
        case "+":
            return a + b
        case "-":
            return a - b
        case "*":
            return a * b
        case "/":
            return div(a, b)
        case _:
            raise ValueError(f"unknown arithmetic operator {op!r}")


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
