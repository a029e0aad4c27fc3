"""Target-specific expression printing on top of the shared printer in ``printers.py``.

Python's ``/`` raises on a zero divisor where the IR (and C) follow IEEE, so in Python every
division becomes a call of the emitted ``_div`` helper. The shared printer has no hook for
binary operators, so each division is printed first (recursively, its operands too) and
stands in the expression as a placeholder variable; a call is an atom, which is exactly how
the printer treats a variable, so parentheses and operation order are unchanged.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Final

from dtcc.ir.nodes import BinOp, Call, Compare, Const, Expr, Neg, Var
from dtcc.ir.printers import print_compare, print_expr

__all__ = ["Used", "c_compare", "python_compare"]

_PLACEHOLDER: Final = 1 << 40  # far above any input index


@dataclass
class Used:
    """Which helpers the printed expressions need, so only those are emitted."""

    names: set[str] = field(default_factory=set)


def _python_call(used: Used) -> Callable[[str, list[str]], str]:
    def call(fn: str, args: list[str]) -> str:
        if fn == "abs":
            return f"abs({args[0]})"
        used.names.add(f"_{fn}")
        return f"_{fn}({', '.join(args)})"

    return call


def _c_call(used: Used) -> Callable[[str, list[str]], str]:
    def call(fn: str, args: list[str]) -> str:
        if fn == "abs":
            used.names.add("math")
            return f"fabs({args[0]})"
        used.names.add(f"dtcc_{fn}")
        return f"dtcc_{fn}({', '.join(args)})"

    return call


def _python_expr(expr: Expr, var: Callable[[int], str], used: Used) -> str:
    lifted: list[str] = []

    def lift(node: Expr) -> Expr:
        match node:
            case BinOp(op="/", left=left, right=right):
                used.names.add("_div")
                text = (f"_div({_python_expr(left, var, used)}, "
                        f"{_python_expr(right, var, used)})")
                lifted.append(text)
                return Var(_PLACEHOLDER + len(lifted) - 1)
            case BinOp(op=op, left=left, right=right):
                return BinOp(op, lift(left), lift(right))
            case Neg(operand=operand):
                return Neg(lift(operand))
            case Call(fn=fn, args=args):
                return Call(fn, tuple(lift(a) for a in args))
            case Const() | Var():
                return node
            case _:
                raise TypeError(f"not an expression node: {type(node).__name__}")

    def name(index: int) -> str:
        return lifted[index - _PLACEHOLDER] if index >= _PLACEHOLDER else var(index)

    return print_expr(lift(expr), name, _python_call(used))


def python_compare(test: Compare, var: Callable[[int], str], used: Used) -> str:
    """A Python comparison with IEEE division (``_div``) and NaN-exact ``_min``/``_max``."""
    left = _python_expr(test.left, var, used)
    right = _python_expr(test.right, var, used)
    return f"{left} {test.op} {right}"


def c_compare(test: Compare, var: Callable[[int], str], used: Used) -> str:
    """A C99 comparison; ``/`` is IEEE natively, ``min``/``max`` are ternary helpers."""
    return print_compare(test, var, _c_call(used))
