"""Expression printers shared by the DSL text form, every emitter and the closure compiler.

One printer per language family keeps the operation order identical everywhere: a binary
operation's right operand is parenthesised whenever it is itself a binary operation of the
same precedence, so ``a - (b - c)`` and ``(a + b) + c`` never re-associate, and floats print
with ``repr`` (17 significant digits when needed) so every target reads back the same double.
"""

from __future__ import annotations

from collections.abc import Callable

from dtcc.ir.nodes import BinOp, Call, Compare, Const, Expr, Neg, Var
from dtcc.ir.semantics import ARITHMETIC, ATOM

__all__ = ["format_float", "precedence", "print_compare", "print_expr"]


def format_float(value: float) -> str:
    """Shortest round-tripping decimal of a double, always with a decimal point or exponent."""
    text = repr(float(value))
    return text if any(c in text for c in ".en") else f"{text}.0"


def precedence(expr: Expr) -> int:
    """How tightly ``expr`` binds as an operand: its operator's precedence, or ``ATOM``."""
    return ARITHMETIC[expr.op].precedence if isinstance(expr, BinOp) else ATOM


def print_expr(
    expr: Expr,
    var: Callable[[int], str],
    call: Callable[[str, list[str]], str] | None = None,
    detach_constants: bool = False,
) -> str:
    """Render an expression; ``var`` names input ``i``, ``call`` renders a function call.

    ``detach_constants`` prints a negated constant as ``-(0.5)``: the DSL reads ``-0.5`` as
    one literal, so its text form must keep ``Neg(Const(0.5))`` apart from ``Const(-0.5)``.
    """
    render_call = call or (lambda fn, args: f"{fn}({', '.join(args)})")

    def go(node: Expr) -> str:
        match node:
            case Const(value=value):
                return format_float(value)
            case Var(index=index):
                return var(index)
            case Neg(operand=operand):
                inner = go(operand)
                # "--x" would be C's decrement operator: parenthesise a leading minus.
                atom = (precedence(operand) == ATOM and not inner.startswith("-")
                        and not (detach_constants and isinstance(operand, Const)))
                return f"-{inner}" if atom else f"-({inner})"
            case BinOp(op=op, left=left, right=right):
                mine = ARITHMETIC[op].precedence
                left_text = go(left)
                if precedence(left) < mine:
                    left_text = f"({left_text})"
                right_text = go(right)
                if precedence(right) <= mine:
                    right_text = f"({right_text})"
                return f"{left_text} {op} {right_text}"
            case Call(fn=fn, args=args):
                return render_call(fn, [go(a) for a in args])
            case _:
                raise TypeError(f"not an expression node: {type(node).__name__}")

    return go(expr)


def print_compare(
    test: Compare,
    var: Callable[[int], str],
    call: Callable[[str, list[str]], str] | None = None,
) -> str:
    """Render a comparison as ``left op right`` (both operands are plain expressions)."""
    return f"{print_expr(test.left, var, call)} {test.op} {print_expr(test.right, var, call)}"
