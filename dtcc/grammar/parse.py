"""Text to rules: the Lark parse of ``bnf.lark`` and the Transformer that builds the model.

Whitespace choice (PonyGE2's, checked against its ``grammar.py``): the whitespace around
``|`` and at both ends of an alternative is trimmed; inside an alternative, spaces and tabs
are kept verbatim and a run holding line breaks becomes just those line breaks (PonyGE2
drops the indentation around an inner newline).  Unlike PonyGE2, a ``#`` comment does not
end the alternative it follows, a blank alternative is an error instead of being skipped,
and a stray quote is an error instead of being silently dropped.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Iterable, Iterator
from collections.abc import Mapping as AbcMapping
from decimal import Decimal, InvalidOperation
from fractions import Fraction
from importlib import resources
from typing import Any

from lark import Lark, Token, Transformer, UnexpectedCharacters, UnexpectedInput
from lark import UnexpectedToken as LarkUnexpectedToken
from lark.exceptions import VisitError

from dtcc.errors import GrammarError
from dtcc.grammar.model import (
    Alternative,
    Choices,
    Grid,
    Listed,
    NonTerminal,
    Rule,
    Segment,
    Symbol,
    Terminal,
)

__all__ = ["KNOWN_BINDINGS", "parse_rules"]

# GE_RANGE names dtcc's tasks provide, and PonyGE2's names with the dtcc name each falls
# back to when the PonyGE2 name itself is not bound.
KNOWN_BINDINGS: dict[str, tuple[str, ...]] = {
    "n_inputs": (),
    "n_actions": (),
    "n_classes": (),
    "dataset_n_vars": ("n_inputs",),
    "dataset_n_is": ("n_inputs",),
    "dataset_n_os": ("n_classes", "n_actions"),
}

# Friendly labels for the mistakes that reach the parser (everything inside a rule is
# legal text, so these are about what may stand before the first rule).
_EXAMPLES: dict[str, list[str]] = {
    "expected a rule '<name> ::= ...' here (rule names need angle brackets)": [
        "x", " x", "\nx", "x ::= y", "'x'", " 'x'", "|", " |", ">", " >", "\\n", " \\n",
        "GE_RANGE:3", " GE_RANGE:3", "RANGE(0, 1, 1)", " RANGE(0, 1, 1)", "<", " <",
    ],
    "missing '::=' after the rule name": ["<a> x", " <a> x", "\n<a> x", "<a>"],
}
_MISSING_HEAD = "missing '::=' after the rule name"
_NAME = re.compile(r"<([^<>|\s'\"#]+)>")
_UNQUOTE = {"n": "\n", "t": "\t", "\\": "\\", "'": "'", '"': '"'}


class _KeepBadHead:
    """Postlexer that only keeps the ``BAD_HEAD`` terminal alive for the parser to reject.

    Lark drops terminals no rule uses; this one is meant to be unexpected everywhere, so
    the mistake surfaces as a parse error at the right place.
    """

    always_accept = ("BAD_HEAD",)

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        return stream


@functools.cache
def _parser() -> Lark:
    text = resources.files("dtcc.grammar").joinpath("bnf.lark").read_text(encoding="utf-8")
    return Lark(
        text, parser="lalr", lexer="basic", propagate_positions=True,
        maybe_placeholders=False, postlex=_KeepBadHead(),
    )


def _line_col(text: str, pos: int) -> tuple[int, int]:
    line = text.count("\n", 0, pos) + 1
    return line, pos - (text.rfind("\n", 0, pos) + 1) + 1


def _syntax_error(exc: UnexpectedInput, text: str, name: str) -> GrammarError:
    pos = exc.pos_in_stream or 0
    if isinstance(exc, UnexpectedCharacters):
        char = text[pos] if pos < len(text) else ""
        if char in ("'", '"'):
            label = f"unclosed {char} quote: a quoted terminal must end on the same line"
        elif char == "<":
            label = ("unclosed '<': a nonterminal is '<' + a name without spaces, '|' or "
                     "quotes + '>' (quote a literal '<')")
        else:
            label = f"unexpected character {char!r}"
    elif isinstance(exc, LarkUnexpectedToken) and exc.token.type == "BAD_HEAD":
        pos += str(exc.token).index("<")
        label = _MISSING_HEAD
    else:
        found = exc.match_examples(
            _parser().parse, _EXAMPLES, token_type_match_fallback=True, use_accepts=True
        )
        label = found if isinstance(found, str) else "unexpected input"
    exc.pos_in_stream = pos  # type: ignore[assignment]  # Lark's stub says None
    context = exc.get_context(text, span=40).splitlines()
    near = context[0].strip() if context and context[0].strip() else ""
    line, column = _line_col(text, pos)
    suffix = f" near {near!r}" if near else ""
    return GrammarError(f"{name}:{line}:{column}", f"{label}{suffix}")


def parse_rules(
    text: str, name: str, bindings: AbcMapping[str, int] | None = None
) -> tuple[Rule, ...]:
    """Parse grammar text into rules in file order, checking what is local to a rule.

    Raises:
        GrammarError: on a syntax error, an empty alternative, a duplicate rule, a bad
            ``RANGE`` or an unbound ``GE_RANGE``; the message starts ``name:line:column``.
    """
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        raise _syntax_error(exc, text, name) from None
    try:
        rules: tuple[Rule, ...] = _Build(name, dict(bindings or {})).transform(tree)
    except VisitError as exc:
        if isinstance(exc.orig_exc, GrammarError):
            raise exc.orig_exc from None
        raise
    return rules


_Raw = list[Token]


class _Build(Transformer[Token, Any]):
    """Bottom-up construction of frozen rules from the parse tree."""

    def __init__(self, name: str, bindings: dict[str, int]) -> None:
        super().__init__()
        self.name = name
        self.bindings = bindings

    def _error(self, line: int | None, column: int | None, what: str) -> GrammarError:
        return GrammarError(f"{self.name}:{line or 1}:{column or 1}", what)

    def alternative(self, tokens: _Raw) -> _Raw:
        return tokens

    def alternatives(self, children: list[_Raw | Token]) -> list[tuple[Token | None, _Raw]]:
        out: list[tuple[Token | None, _Raw]] = []
        pipe: Token | None = None
        for child in children:
            if isinstance(child, Token):
                pipe = child
            else:
                out.append((pipe, child))
        return out

    def rule(self, children: list[Any]) -> Rule:
        head: Token = children[0]
        match = _NAME.match(str(head))
        assert match is not None  # the lexer only makes RULE_HEAD tokens that match
        rule_name = match.group(1)
        segments: list[Segment] = []
        for pipe, raw in children[1]:
            where = pipe or head
            line, column = (where.line, where.column) if pipe else (head.end_line, head.end_column)
            piece = self._alternative(rule_name, raw, line, column)
            if isinstance(piece, Alternative) and segments and isinstance(segments[-1], Listed):
                segments[-1] = Listed((*segments[-1].alternatives, piece))
            elif isinstance(piece, Alternative):
                segments.append(Listed((piece,)))
            else:
                segments.append(piece)
        return Rule(rule_name, Choices(tuple(segments)), head.line or 1, head.column or 1)

    def start(self, children: list[Any]) -> tuple[Rule, ...]:
        rules = [c for c in children if isinstance(c, Rule)]
        seen: dict[str, Rule] = {}
        for rule in rules:
            if rule.name in seen:
                raise self._error(
                    rule.line, rule.column,
                    f"duplicate rule <{rule.name}> (first defined at line {seen[rule.name].line})",
                )
            seen[rule.name] = rule
        return tuple(rules)

    def _alternative(
        self, rule: str, raw: _Raw, line: int | None, column: int | None
    ) -> Alternative | Grid:
        tokens = _trim(raw)
        if not tokens:
            raise self._error(
                line, column, f"empty alternative in <{rule}> (write '' for the empty string)"
            )
        first = tokens[0]
        special = [t for t in tokens if t.type in ("GE_RANGE", "RANGE")]
        if special:
            if len(tokens) > 1:
                kind = "GE_RANGE" if special[0].type == "GE_RANGE" else "RANGE(...)"
                raise self._error(
                    special[0].line, special[0].column,
                    f"{kind} must be the whole alternative in <{rule}>",
                )
            if first.type == "RANGE":
                return self._range(first)
            return self._ge_range(first)
        if first.type == "TEXT" and str(first).startswith("RANGE("):
            raise self._error(
                first.line, first.column,
                "malformed RANGE: expected RANGE(start, stop, step) closed on the same line",
            )
        symbols = _symbols(tokens)
        return Alternative(symbols, first.line or 1, first.column or 1)

    def _range(self, token: Token) -> Grid:
        inner = str(token)[str(token).index("(") + 1 : -1]
        texts = [part.strip() for part in inner.split(",")]
        if len(texts) != 3:
            raise self._error(
                token.line, token.column,
                f"RANGE needs 3 numbers (start, stop, step), got {len(texts)}: {str(token)!r}",
            )
        start, stop, step = (self._number(token, part) for part in texts)
        if step <= 0:
            raise self._error(
                token.line, token.column, f"RANGE step must be > 0, got {texts[2]}"
            )
        if stop <= start:
            raise self._error(
                token.line, token.column,
                f"RANGE stop must be greater than start, got start {texts[0]}, stop {texts[1]}",
            )
        count = math.ceil(Fraction(stop - start) / Fraction(step))
        return Grid(start, step, count, token.line or 1, token.column or 1)

    def _number(self, token: Token, text: str) -> Decimal:
        try:
            value = Decimal(text)
        except InvalidOperation:
            value = Decimal("nan")
        if not value.is_finite() or "_" in text:
            raise self._error(
                token.line, token.column, f"RANGE argument {text!r} is not a decimal number"
            )
        return value

    def _ge_range(self, token: Token) -> Grid:
        key = str(token).split(":", 1)[1]
        if key.isdigit():
            count = int(key)
        else:
            count = self._binding(token, key)
        if count < 1:
            raise self._error(
                token.line, token.column, f"GE_RANGE:{key} is empty (needs at least 1 value)"
            )
        return Grid(Decimal(0), Decimal(1), count, token.line or 1, token.column or 1)

    def _binding(self, token: Token, key: str) -> int:
        if not key:
            raise self._error(token.line, token.column, "GE_RANGE: needs a number or a name")
        for candidate in (key, *KNOWN_BINDINGS.get(key, ())):
            if candidate in self.bindings:
                value = self.bindings[candidate]
                if isinstance(value, bool) or not isinstance(value, int):
                    raise self._error(
                        token.line, token.column,
                        f"GE_RANGE:{key}: binding {candidate} must be an integer, got {value!r}",
                    )
                return value
        if key in KNOWN_BINDINGS:
            raise self._error(
                token.line, token.column,
                f"GE_RANGE:{key} needs a value: bind {key} (e.g. --define {key}=4)",
            )
        known = ", ".join(KNOWN_BINDINGS)
        raise self._error(
            token.line, token.column,
            f"unknown GE_RANGE name {key!r} (known: {known}; or bind it with --define)",
        )


def _trim(raw: _Raw) -> _Raw:
    start, stop = 0, len(raw)
    while start < stop and raw[start].type == "WS":
        start += 1
    while stop > start and raw[stop - 1].type == "WS":
        stop -= 1
    return raw[start:stop]


def _unquote(body: str) -> str:
    return re.sub(r"\\(.)", lambda m: _UNQUOTE.get(m.group(1), m.group(0)), body)


def _pieces(tokens: Iterable[Token]) -> Iterator[Symbol]:
    """Each token as a symbol; runs of whitespace (split by comments) are merged first."""
    pending = ""
    for token in tokens:
        if token.type == "WS":
            pending += str(token)
            continue
        if pending:
            breaks = pending.count("\n")
            yield Terminal("\n" * breaks if breaks else pending.replace("\r", ""))
            pending = ""
        value = str(token)
        if token.type == "NONTERMINAL":
            yield NonTerminal(value[1:-1], token.line or 1, token.column or 1)
        elif token.type == "QUOTED":
            yield Terminal(_unquote(value[1:-1]))
        elif token.type == "ESCAPE":
            yield Terminal(_UNQUOTE[value[1]])
        else:
            yield Terminal(value)


def _symbols(tokens: Iterable[Token]) -> tuple[Symbol, ...]:
    out: list[Symbol] = []
    for piece in _pieces(tokens):
        if isinstance(piece, Terminal):
            if not piece.text:
                continue
            if out and isinstance(out[-1], Terminal):
                out[-1] = Terminal(out[-1].text + piece.text)
                continue
        out.append(piece)
    return tuple(out)
