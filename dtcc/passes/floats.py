"""Floating-point facts the proven passes stand on: the order of doubles and rounding bounds.

The passes reason over exact rationals, but the targets evaluate tests in IEEE-754 doubles.
Two tools bridge the gap:

- ``key``/``unkey`` number the finite doubles in order (``-0.0`` just below ``+0.0``), so a
  monotone float test can be binary-searched over *every* double: that gives the exact
  boundary a rewritten one-variable test must reproduce (``fl(x + 2**53) - 2**53 < 0.1`` is
  ``x <= 0.5``, not ``x < 0.1``);
- ``rounding_error`` bounds how far the float value of an expression can be from its real
  value over a box of inputs, by forward error analysis of each rounded operation
  (``|fl(a ∘ b) - a ∘ b| <= u·|a ∘ b| + η`` with ``u = 2**-53`` and ``η = 2**-1075`` for a
  product or quotient that underflows; sums of doubles underflow exactly). It also rules
  out overflow: an operation whose value could leave the finite doubles has no bound.
  A proof that keeps this margin from every threshold holds for the float evaluation.
"""

from __future__ import annotations

import math
import struct
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction

from dtcc.ir.nodes import BinOp, Call, Const, Expr, Neg, Var

__all__ = [
    "MAX_KEY",
    "MIN_KEY",
    "Range",
    "first_true",
    "key",
    "rounding_error",
    "unkey",
]

_SIGN = 1 << 63
MAX_KEY = struct.unpack("<q", struct.pack("<d", sys.float_info.max))[0]
"""The key of the largest finite double."""
MIN_KEY = -MAX_KEY - 1
"""The key of the most negative finite double."""
_U = Fraction(1, 2**53)
_ETA = Fraction(1, 2**1075)
_SAFE = Fraction(sys.float_info.max) / 2  # values and errors kept below this cannot overflow


def key(x: float) -> int:
    """An integer that orders doubles as the reals do, with ``-0.0`` just below ``+0.0``."""
    bits: int = struct.unpack("<Q", struct.pack("<d", x))[0]
    return -(bits & (_SIGN - 1)) - 1 if bits & _SIGN else bits


def unkey(k: int) -> float:
    """The double whose ``key`` is ``k``."""
    bits = k if k >= 0 else (-k - 1) | _SIGN
    value: float = struct.unpack("<d", struct.pack("<Q", bits))[0]
    return value


def first_true(pred: Callable[[int], bool], low: int, high: int) -> int:
    """The smallest ``k`` in ``[low, high]`` with ``pred(k)``, for ``pred`` false-then-true.

    ``pred(high)`` must be true; about 64 calls cover every double.
    """
    while low < high:
        middle = (low + high) // 2
        if pred(middle):
            high = middle
        else:
            low = middle + 1
    return low


@dataclass(frozen=True, slots=True)
class Range:
    """The real value of an expression over a box, and how far its float value can be off.

    ``low``/``high`` are ``None`` when unbounded; ``error`` is ``None`` when no bound holds
    (an unbounded operand of a rounded operation, or a possible overflow).
    """

    low: Fraction | None
    high: Fraction | None
    error: Fraction | None

    @property
    def size(self) -> Fraction | None:
        """The largest magnitude of the real value, ``None`` if unbounded."""
        if self.low is None or self.high is None:
            return None
        return max(abs(self.low), abs(self.high))


Box = Sequence[tuple[float, float]]


def rounding_error(expr: Expr, box: Box) -> Fraction | None:
    """A bound on ``|float value - real value|`` of ``expr`` for every input in ``box``."""
    return _range(expr, box).error


def _end(value: float) -> Fraction | None:
    return None if math.isinf(value) else Fraction(value)


def _range(expr: Expr, box: Box) -> Range:
    match expr:
        case Const(value=value):
            return Range(Fraction(value), Fraction(value), Fraction(0))
        case Var(index=index):
            low, high = box[index] if index < len(box) else (-math.inf, math.inf)
            return Range(_end(low), _end(high), Fraction(0))
        case Neg(operand=operand):
            inner = _range(operand, box)
            return Range(None if inner.high is None else -inner.high,
                         None if inner.low is None else -inner.low, inner.error)
        case BinOp(op=op, left=left, right=right):
            return _binop(op, _range(left, box), _range(right, box))
        case Call():
            return Range(None, None, None)
        case _:
            raise TypeError(f"not an expression node: {type(expr).__name__}")


def _binop(op: str, a: Range, b: Range) -> Range:
    low, high = _interval(op, a, b)
    result = Range(low, high, None)
    size, sa, sb = result.size, a.size, b.size
    if size is None or sa is None or sb is None or a.error is None or b.error is None:
        return result
    ea, eb = a.error, b.error
    if op in ("+", "-"):
        error = ea + eb + _U * (size + ea + eb)
    elif op == "*":
        carried = sa * eb + sb * ea + ea * eb
        error = carried + _U * (size + carried) + _ETA
    elif eb == 0 and b.low == b.high and b.low:
        carried = ea / abs(b.low)
        error = carried + _U * (size + carried) + _ETA
    else:
        return result
    if size + error > _SAFE or sa + ea > _SAFE or sb + eb > _SAFE:
        return result
    return Range(low, high, error)


def _interval(op: str, a: Range, b: Range) -> tuple[Fraction | None, Fraction | None]:
    """Exact interval arithmetic over the reals (``None`` for an infinite end)."""
    if None in (a.low, a.high, b.low, b.high):
        return None, None
    al, ah, bl, bh = a.low, a.high, b.low, b.high
    assert al is not None and ah is not None and bl is not None and bh is not None
    if op == "+":
        return al + bl, ah + bh
    if op == "-":
        return al - bh, ah - bl
    if op == "*":
        corners = [al * bl, al * bh, ah * bl, ah * bh]
        return min(corners), max(corners)
    if bl <= 0 <= bh:
        return None, None
    corners = [al / bl, al / bh, ah / bl, ah / bh]
    return min(corners), max(corners)
