"""Policy DSL text (a phenotype) to the frozen IR, with errors that point into the text.

Valid phenotypes are read first by ``dtcc.ir.fastparse`` (same IR, about thirty times
faster); whatever it does not accept comes here. Evolution parses thousands of phenotypes,
so the Lark parser is built once per process,
LALR(1), with the IR-building Transformer applied inline at each reduction: no parse tree is
materialised, and a 300-deep nest of ``if``s never recurses in Python (the LALR stack is a
list). The text is only ever tokenised, never ``exec``'d or ``eval``'d.

Per-call facts (the task's input names, the next leaf id, the text for error snippets) live
in a context variable, so the one shared parser is safe to use from several threads. Leaf ids
are assigned as leaves are reduced, which is left to right in the text: pre-order.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from contextvars import ContextVar
from dataclasses import dataclass, field
from functools import cache
from importlib.resources import files
from typing import Final, cast

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from dtcc.errors import IRError
from dtcc.ir.fastparse import fast_parse, lower_dot
from dtcc.ir.limits import check_depth, check_expr_depth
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
from dtcc.ir.program import Signature
from dtcc.ir.typecheck import output_problem, typecheck, variable_problem

__all__ = ["parse", "parse_expr"]

_SNIPPET: Final = 24  # characters of context shown on each side of an error


@dataclass
class _State:
    text: str
    task: Signature | None
    names: dict[str, int] = field(default_factory=dict)
    next_leaf: int = 0


_STATE: ContextVar[_State] = ContextVar("dtcc_ir_parse_state")


def _where(text: str, pos: int) -> str:
    line = text.count("\n", 0, pos) + 1
    column = pos - (text.rfind("\n", 0, pos) + 1) + 1
    return f"{line}:{column}"


def _snippet(text: str, pos: int) -> str:
    """Up to ``_SNIPPET`` characters either side of ``pos``, one line, ``^`` at ``pos``."""
    start, end = max(0, pos - _SNIPPET), min(len(text), pos + _SNIPPET)
    flat = text[start:end].translate(str.maketrans("\n\r\t", "   "))
    cut = pos - start
    return (
        ("…" if start > 0 else "") + flat[:cut] + "^" + flat[cut:]
        + ("…" if end < len(text) else "")
    )


def located(text: str, pos: int, what: str) -> IRError:
    """An ``IRError`` at offset ``pos`` of ``text``: ``line:column: what near "…^…"``."""
    return IRError(f'{what} near "{_snippet(text, pos)}"', where=_where(text, pos))


def _fail(token: Token, what: str) -> IRError:
    return located(_STATE.get().text, token.start_pos or 0, what)


@v_args(inline=True)
class _Builder(Transformer[Token, Tree | Expr]):
    """Reduction callbacks that build IR nodes directly (see the module docstring)."""

    # --- trees ---------------------------------------------------------------------------
    def split(self, test: Compare, then: Tree, other: Tree) -> Split:
        return Split(test, then, other)

    def _leaf(self, token: Token, output: Output) -> Leaf:
        state = _STATE.get()
        if state.task is not None:
            problem = output_problem(output, state.task)
            if problem is not None:
                raise _fail(token, problem)
        state.next_leaf += 1
        return Leaf(state.next_leaf - 1, output)

    def learned(self, token: Token) -> Leaf:
        return self._leaf(token, Learned())

    def action(self, k: Token) -> Leaf:
        return self._leaf(k, Action(_integer(k)))

    def slot(self, k: Token) -> Leaf:
        return self._leaf(k, Slot(_integer(k)))

    def value(self, v: Token) -> Leaf:
        return self._leaf(v, Value(_number(v)))

    # --- conditions ----------------------------------------------------------------------
    def infix(self, left: Expr, op: Token, right: Expr) -> Compare:
        return Compare(str(op), left, right)  # type: ignore[arg-type]  # COMP's own regex

    def lt(self, left: Expr, right: Expr) -> Compare:
        return Compare("<", left, right)

    def gt(self, left: Expr, right: Expr) -> Compare:
        return Compare(">", left, right)

    def le(self, left: Expr, right: Expr) -> Compare:
        return Compare("<=", left, right)

    def ge(self, left: Expr, right: Expr) -> Compare:
        return Compare(">=", left, right)

    def eq(self, left: Expr, right: Expr) -> Compare:
        return Compare("==", left, right)

    def ne(self, left: Expr, right: Expr) -> Compare:
        return Compare("!=", left, right)

    # --- expressions ---------------------------------------------------------------------
    def add(self, left: Expr, right: Expr) -> BinOp:
        return BinOp("+", left, right)

    def sub(self, left: Expr, right: Expr) -> BinOp:
        return BinOp("-", left, right)

    def mul(self, left: Expr, right: Expr) -> BinOp:
        return BinOp("*", left, right)

    def div(self, left: Expr, right: Expr) -> BinOp:
        return BinOp("/", left, right)

    def neg(self, operand: Expr) -> Neg:
        return Neg(operand)

    def const(self, token: Token) -> Const:
        return Const(_number(token))

    def indexed(self, name: Token, index: Token) -> Var:
        if name != "x":
            raise _fail(name, f"unknown indexed variable {str(name)!r} (write inputs as x[i])")
        return _variable(index, _integer(index))

    def named(self, name: Token) -> Var:
        state = _STATE.get()
        index = state.names.get(str(name))
        if index is None:
            raise _fail(name, _unknown_name(str(name), state.task))
        return Var(index)

    def abs(self, arg: Expr) -> Call:
        return Call("abs", (arg,))

    def min(self, a: Expr, b: Expr) -> Call:
        return Call("min", (a, b))

    def max(self, a: Expr, b: Expr) -> Call:
        return Call("max", (a, b))

    def dot(self, keyword: Token, *weights: Expr) -> Expr:
        task = _STATE.get().task
        if task is not None and len(weights) != task.n_inputs:
            raise _fail(keyword, f"dot has {len(weights)} weights but the task has "
                                 f"{task.n_inputs} inputs")
        return lower_dot(weights)


def _number(token: Token) -> float:
    value = float(token)
    if not math.isfinite(value):
        raise _fail(token, f"number {str(token)!r} is too large for a double")
    return value


def _integer(token: Token) -> int:
    if not token.isdigit():
        raise _fail(token, f"expected an integer >= 0, found {str(token)!r}")
    return int(token)


def _variable(token: Token, index: int) -> Var:
    task = _STATE.get().task
    if task is not None:
        problem = variable_problem(index, task)
        if problem is not None:
            raise _fail(token, problem)
    return Var(index)


def _unknown_name(name: str, task: Signature | None) -> str:
    if task is None:
        return f"unknown variable {name!r} (no task given: write inputs as x[i])"
    known = ", ".join(task.input_names[:8]) + (", …" if task.n_inputs > 8 else "")
    return f"unknown variable {name!r} (the task's inputs: {known or 'none'})"


@cache
def _parser() -> Lark:
    grammar = files("dtcc.ir").joinpath("policy.lark").read_text(encoding="utf-8")
    return Lark(grammar, parser="lalr", lexer="contextual", start=["policy", "expression"],
                propagate_positions=True, transformer=_Builder(), maybe_placeholders=False)


def _run(text: str, task: Signature | None, start: str) -> Tree | Expr:
    names = {n: i for i, n in enumerate(task.input_names)} if task is not None else {}
    reset = _STATE.set(_State(text, task, names))
    try:
        result = cast("Tree | Expr", _parser().parse(text, start=start))
    except UnexpectedInput as exc:
        raise _syntax_error(text, exc) from None
    finally:
        _STATE.reset(reset)
    return result


def parse(text: str, task: Signature | None = None) -> Tree:
    """Parse a phenotype into an IR tree, leaf ids numbered in pre-order.

    Args:
        text: Policy DSL text (DESIGN.md, "Policy DSL"); whitespace and newlines are free.
        task: The task's signature. With it, input names resolve to their index, ``dot``
            must have one weight per input, and the tree is type-checked against the task;
            without it, only ``x[i]`` names inputs.

    Raises:
        IRError: ``line:column: what near "…^…"`` for text that does not parse or does not
            fit the task; ``DepthError`` for a tree deeper than ``dtcc.ir.limits`` allows.
    """
    fast = fast_parse(text, task)
    tree = fast if fast is not None else _run(text, task, "policy")
    if not isinstance(tree, Leaf | Split):  # the grammar's start rule only yields trees
        raise IRError(f"not a tree: {type(tree).__name__}")
    check_depth(tree)
    if task is not None:
        typecheck(tree, task)
    return tree


def parse_expr(text: str, task: Signature | None = None) -> Expr:
    """Parse one real expression (for tests and tools); names resolve as in ``parse``."""
    expr = _run(text, task, "expression")
    if isinstance(expr, Leaf | Split):
        raise IRError(f"not an expression: {type(expr).__name__}")
    return check_expr_depth(expr)


# --- syntax errors -------------------------------------------------------------------------

_ARITH: Final = frozenset({"PLUS", "MINUS", "STAR", "SLASH"})
_WORDS: Final = {
    "$END": "end of input", "_THEN": "'then'", "_ELSE": "'else'", "LPAR": "'('",
    "RPAR": "')'", "LSQB": "'['", "RSQB": "']'", "COMMA": "','", "NUMBER": "a number",
    "COMP": "a comparison (< <= > >= == !=)",
}
_ORDER: Final = tuple(_WORDS)


def _describe(expected: Iterable[str]) -> str:
    """Lark's expected terminal set in words: the category when one fits, else a list."""
    names = set(expected)
    if "_IF" in names:
        return "a tree (if, leaf, action(k), slot(k) or value(v))"
    if "_LT" in names:
        return "a condition"
    if "NUMBER" in names and "NAME" in names:
        return "an expression"
    known = sorted(names & set(_WORDS), key=_ORDER.index)
    parts = [_WORDS[n] for n in known]
    if names & _ARITH:
        parts.append("an arithmetic operator")
    parts += sorted(n.lower() for n in names - set(_WORDS) - _ARITH)
    if not parts:
        return "nothing more"
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " or " + parts[-1]


def _expected(exc: UnexpectedInput, fallback: Iterable[str]) -> set[str]:
    """The terminals that can really come next.

    LALR merges lookaheads, so the set Lark reports names terminals that fit other contexts;
    asking the interactive parser which terminals it can shift (after any reductions) gives
    the exact set. Only the error path pays for it.
    """
    interactive = getattr(exc, "interactive_parser", None)
    if interactive is not None:
        return set(interactive.accepts())
    return set(fallback)


def _syntax_error(text: str, exc: UnexpectedInput) -> IRError:
    end = len(text.rstrip())
    if isinstance(exc, UnexpectedToken):
        token = exc.token
        expected = _describe(_expected(exc, exc.expected))
        if token.type == "$END":
            return located(text, end, f"expected {expected}, found end of input")
        return located(text, token.start_pos or 0, f"expected {expected}, found {str(token)!r}")
    if isinstance(exc, UnexpectedCharacters):
        pos = exc.pos_in_stream or 0
        expected = _describe(_expected(exc, exc.allowed))
        return located(text, pos, f"expected {expected}, found {text[pos]!r}")
    if isinstance(exc, UnexpectedEOF):
        return located(text, end, f"expected {_describe(exc.expected)}, found end of input")
    return located(text, 0, str(exc).splitlines()[0])
