"""Conditions in words for the rule sheet: labels, units, readable numbers, raw units.

A reviewer reads ``pole angle θ < 0.022 rad``, not ``x[2] < 0.022``. A test on one input is
solved for it (in raw units, undoing the min-max feature stage); an oblique test is shown as
written and, when linear, also solved for its dominant input, the one with the largest
weight in raw units. The algebra is exact (sympy on the doubles' exact rationals); only the
final numbers are rounded, to four significant digits, because prose is read, not run.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Final

from dtcc.emit.common import stage_code
from dtcc.ir.nodes import BinOp, Call, Compare, Const, Expr, Neg, Var
from dtcc.ir.program import InputSpec, Program
from dtcc.ir.semantics import ARITHMETIC, ATOM, COMPARISONS

__all__ = ["Phrase", "describe", "number", "symbols"]

_SUPERSCRIPT: Final = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")

Escape = Callable[[str], str]


def number(value: float) -> str:
    """Four significant digits, a true minus sign, powers of ten as ``·10⁻⁵``."""
    text = f"{value:.4g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}·10{str(int(exponent)).translate(_SUPERSCRIPT)}"
    return text.replace("-", "−", 1) if text.startswith("-") else text


def _exact(value: Any) -> str:
    """``number`` for an exact sympy rational, even beyond the range of a double."""
    as_float = float(value)
    if value == 0 or (math.isfinite(as_float) and abs(as_float) > 1e-300):
        return number(as_float)
    import sympy

    exponent = int(sympy.floor(sympy.log(abs(value), 10)))
    mantissa = float(value / sympy.Integer(10) ** exponent)
    if abs(round(mantissa, 3)) >= 10.0:
        mantissa, exponent = mantissa / 10.0, exponent + 1
    text = f"{mantissa:.4g}·10{str(exponent).translate(_SUPERSCRIPT)}"
    return text.replace("-", "−", 1) if text.startswith("-") else text


def symbols(inputs: tuple[InputSpec, ...]) -> list[str]:
    """A short symbol per input: the label's last word when it is one (``θ``), else the name.

    Symbols that two inputs share fall back to the names, so formulas stay unambiguous.
    """
    found = []
    for spec in inputs:
        words = spec.label.split()
        short = len(words) > 1 and len(words[-1]) <= 3 and words[-1].isalpha()
        found.append(words[-1] if short else spec.name)
    return [s if found.count(s) == 1 else spec.name for s, spec in zip(found, inputs, strict=True)]


@dataclass(frozen=True)
class Phrase:
    """A split's test in words, for its then branch (``yes``) and its else branch (``no``)."""

    yes: str
    no: str
    exact_else: bool
    """False when the else words are not the test's complement for NaN (all but ``!=``)."""


def _words(op: str) -> str:
    return COMPARISONS[op].prose


def _negated(op: str) -> str:
    return COMPARISONS[op].negated


def _prose(node: Expr, names: list[str]) -> tuple[str, int]:
    match node:
        case Const(value=value):
            return number(value), ATOM
        case Var(index=index):
            return names[index], ATOM
        case Neg(operand=operand):
            inner, prec = _prose(operand, names)
            return (f"−({inner})" if prec < ATOM or inner.startswith("−") else f"−{inner}",
                    ATOM)
        case BinOp(op=op, left=left, right=right):
            mine = ARITHMETIC[op].precedence
            left_text, left_prec = _prose(left, names)
            if left_prec < mine:
                left_text = f"({left_text})"
            right_text, right_prec = _prose(right, names)
            if op == "+" and right_text.startswith("−") and right_prec >= 2:
                return f"{left_text} − {right_text[1:]}", mine
            if right_prec <= mine or right_text.startswith("−"):
                right_text = f"({right_text})"
            sep = "" if op == "*" else " "
            return f"{left_text}{sep}{ARITHMETIC[op].prose}{sep}{right_text}", mine
        case Call(fn="abs", args=(arg,)):
            return f"|{_prose(arg, names)[0]}|", ATOM
        case Call(fn=fn, args=args):
            return f"{fn}({', '.join(_prose(a, names)[0] for a in args)})", ATOM
        case _:
            raise TypeError(f"not an expression node: {type(node).__name__}")


def _to_sympy(node: Expr, inputs: list[Any]) -> Any:
    import sympy

    match node:
        case Const(value=value):
            return sympy.Rational(value)
        case Var(index=index):
            return inputs[index]
        case Neg(operand=operand):
            return -_to_sympy(operand, inputs)
        case BinOp(op=op, left=left, right=right):
            return ARITHMETIC[op].exact(_to_sympy(left, inputs), _to_sympy(right, inputs))
        case Call(fn=fn, args=args):
            values = [_to_sympy(a, inputs) for a in args]
            return {"abs": sympy.Abs, "min": sympy.Min, "max": sympy.Max}[fn](*values)
        case _:
            raise TypeError(f"not an expression node: {type(node).__name__}")


def _linear(test: Compare, program: Program) -> tuple[dict[int, Any], Any] | None:
    """Raw-unit weights and constant of ``left - right`` when the test is linear, else None."""
    simple = _one_input(test, program)
    if simple is not None:
        return simple
    import sympy

    raw = [sympy.Symbol(f"x{i}", real=True) for i in range(len(program.inputs))]
    tree_inputs = [x if derived is None else _to_sympy(derived, raw)
                   for x, derived in zip(raw, stage_code(program).derived, strict=True)]
    try:
        diff = sympy.expand(_to_sympy(test.left, tree_inputs)
                            - _to_sympy(test.right, tree_inputs))
    except (TypeError, ValueError):  # e.g. max(v, 1 / 0): sympy's zoo is not comparable
        return None
    if diff.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        return None
    try:
        poly = sympy.Poly(diff, *raw)
    except sympy.PolynomialError:
        return None
    if poly.total_degree() > 1:
        return None
    weights = {i: poly.coeff_monomial(x) for i, x in enumerate(raw) if poly.coeff_monomial(x) != 0}
    return weights, poly.coeff_monomial(1)


def _one_input(test: Compare, program: Program) -> tuple[dict[int, Any], Any] | None:
    """``_linear`` of ``x op c`` on a raw input, without sympy (most trees' every test).

    The weight is 1 and the constant −c, exactly; sympy (a third of a second to import)
    is only needed for derived inputs, several inputs or arithmetic.
    """
    left, right = test.left, test.right
    if not (isinstance(left, Var) and isinstance(right, Const)):
        return None
    value = right.value
    if stage_code(program).derived[left.index] is not None or not (
            value == 0 or 1e-300 < abs(value) < math.inf):
        return None
    return {left.index: Fraction(1)}, -Fraction(value)


def _solved(weights: dict[int, Any], constant: Any,
            op: str) -> tuple[int, str, dict[int, Any], Any]:
    """Solve ``Σ w·x + c op 0`` for the input with the largest |w|: (input, op, rhs)."""
    dominant = max(sorted(weights), key=lambda i: abs(weights[i]))
    a = weights[dominant]
    solved_op = COMPARISONS[op].flipped if a < 0 else op
    rhs = {i: -w / a for i, w in weights.items() if i != dominant}
    return dominant, solved_op, rhs, -constant / a


def _rhs_text(rhs: dict[int, Any], constant: Any, syms: list[str]) -> str:
    text = _exact(constant) if constant != 0 or not rhs else ""
    for i, w in sorted(rhs.items()):
        value = float(w)
        magnitude = "" if abs(w) == 1 else f"{_exact(abs(w))}·"
        sign = "−" if value < 0 else "+"
        text = (f"{text} {sign} " if text else ("−" if value < 0 else "")) + magnitude + syms[i]
    return text


def describe(test: Compare, program: Program, esc: Escape) -> Phrase:
    """The test in words; ``esc`` escapes user text (labels, units) for the destination."""
    syms = [esc(s) for s in symbols(program.inputs)]
    code = stage_code(program)
    shown = [s if derived is None else code.symbol.format(s)
             for s, derived in zip(syms, code.derived, strict=True)]
    linear = _linear(test, program)
    exact_else = test.op == "!="

    def written(op: str) -> str:
        return (f"{_prose(test.left, shown)[0]} {_words(op)} "
                f"{_prose(test.right, shown)[0]}")

    if linear is None or not linear[0]:
        return Phrase(written(test.op), written(_negated(test.op)), exact_else)
    weights, constant = linear
    dominant, op, rhs, value = _solved(weights, constant, test.op)
    if not rhs:
        spec = program.inputs[dominant]
        label, unit = esc(spec.label or spec.name), esc(spec.unit)
        threshold = _exact(value) + (f" {unit}" if unit else "")
        return Phrase(f"{label} {_words(op)} {threshold}",
                      f"{label} {_words(_negated(op))} {threshold}", exact_else)
    right = _rhs_text(rhs, value, syms)

    def both(test_op: str, solved_op: str) -> str:
        solved = f"{syms[dominant]} {_words(solved_op)} {right}"
        as_written = written(test_op)
        return as_written if as_written == solved else f"{as_written} ⇔ {solved} (raw units)"

    return Phrase(both(test.op, op), both(_negated(test.op), _negated(op)), exact_else)
