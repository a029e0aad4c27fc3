"""Text to rules: the tokens of ``bnf.lark`` (see ``lex.py``) built into the frozen model.

Whitespace choice (PonyGE2's, checked against its ``grammar.py``): the whitespace around
``|`` and at both ends of an alternative is trimmed; inside an alternative, spaces and tabs
are kept verbatim and a run holding line breaks becomes just those line breaks (PonyGE2
drops the indentation around an inner newline).  Unlike PonyGE2, a ``#`` comment does not
end the alternative it follows, a blank alternative is an error instead of being skipped,
and a stray quote is an error instead of being silently dropped.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Iterator
from collections.abc import Mapping as AbcMapping
from decimal import Decimal, InvalidOperation
from fractions import Fraction

from lark import UnexpectedCharacters, UnexpectedInput
from lark import UnexpectedToken as LarkUnexpectedToken

from dtcc.errors import GrammarError
from dtcc.grammar.lex import Lines, Malformed, Tok, alternatives, parser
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
from dtcc.validate import check_int

__all__ = ["KNOWN_BINDINGS", "MAX_PRODUCTIONS", "decimal_int", "parse_rules"]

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
            parser().parse, _EXAMPLES, token_type_match_fallback=True, use_accepts=True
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

    One linear pass: tokens stream from ``lex.tokens`` into the builder, one alternative
    at a time, so time and memory grow with the file, whatever its shape.  A syntax error
    anywhere outranks a defect the builder found earlier in the file, as it would if the
    whole text were parsed first.

    Raises:
        GrammarError: on a syntax error, an empty alternative, a duplicate rule, a bad
            ``RANGE`` or an unbound ``GE_RANGE``; the message starts ``name:line:column``.
    """
    stream = alternatives(text)
    build = _Build(name, dict(bindings or {}), Lines(text))
    try:
        for head, pos, raw in stream:
            if head is not None:
                build.head(head)
            build.alternative(pos, raw)
        return build.finish()
    except Malformed as bad:
        raise _lark_error(text, name, bad) from None
    except GrammarError:
        try:
            for _ in stream:
                pass
        except Malformed as bad:
            raise _lark_error(text, name, bad) from None
        raise


_PROBE_HEAD = "<_> ::="  # no space after: it would join a line break that starts a BAD_HEAD


def _lark_error(text: str, name: str, bad: Malformed) -> GrammarError:
    """Lark's parser on what the scanner refused: the error as the reference says it.

    Lark is not run on the whole file, whose tree could take it seconds: inside a rule
    its state at any token boundary is the same, so a rule head plus the text from the
    refused token to the end of its line suffices (a token's match depends only on the
    text from its start; none that can be refused spans lines); before the first rule,
    the text up to that line is only whitespace and the token.
    """
    body = bad.pos
    while body < len(text) and text[body] in "\r\n":
        body += 1  # a BAD_HEAD starts with the line break before the head
    end = text.find("\n", body)
    stop = len(text) if end < 0 else end + 1
    if bad.in_rules:
        probe, shift = _PROBE_HEAD + text[bad.pos : stop], bad.pos - len(_PROBE_HEAD)
    else:
        probe, shift = text[:stop], 0
    try:
        parser().parse(probe)
    except UnexpectedInput as exc:
        exc.pos_in_stream = (exc.pos_in_stream or 0) + shift  # type: ignore[assignment]
        return _syntax_error(exc, text, name)
    return GrammarError(f"{name}:1:1", "unexpected input")  # the two never disagree


_Raw = list[Tok]

MAX_PRODUCTIONS = 2**62
"""Most productions a rule may hold: codons are 64-bit integers, and a count this size
still fits every index and random draw."""
_MAX_DIGITS = 300
"""RANGE literals: enough digits for any constant an author types, few enough that exact
arithmetic on them stays instant."""


class _Build:
    """Streaming construction of frozen rules: alternatives are built as each one ends."""

    def __init__(self, name: str, bindings: dict[str, int], lines: Lines) -> None:
        self.name = name
        self.bindings = bindings
        self.lines = lines
        self.rules: list[Rule] = []
        self.seen: dict[str, Rule] = {}
        self.duplicate: GrammarError | None = None
        self.rule_name = ""
        self.rule_pos = -1  # offset of the current rule's head; -1 before the first rule
        self.segments: list[Segment] = []
        self.listed: list[Alternative] = []
        self.total = 0

    def _error(self, pos: int, what: str) -> GrammarError:
        line, column = self.lines.at(pos)
        return GrammarError(f"{self.name}:{line}:{column}", what)

    def head(self, token: Tok) -> None:
        """A rule head ``<name> ::=``: the rule before it is complete."""
        self._close_rule()
        match = _NAME.match(token[1])
        assert match is not None  # the lexer only makes RULE_HEAD tokens that match
        self.rule_name, self.rule_pos = match.group(1), token[2]

    def finish(self) -> tuple[Rule, ...]:
        """All rules in file order, once the last token is in."""
        self._close_rule()
        if self.duplicate is not None:
            raise self.duplicate
        return tuple(self.rules)

    def alternative(self, pos: int, raw: _Raw) -> None:
        """The next alternative of the current rule (``pos``: where to report it empty)."""
        piece = self._alternative(self.rule_name, raw, pos)
        if isinstance(piece, Alternative):
            self.listed.append(piece)
            self.total += 1
        else:
            if self.listed:
                self.segments.append(Listed(tuple(self.listed)))
                self.listed = []
            self.segments.append(piece)
            self.total += piece.count
        if self.total > MAX_PRODUCTIONS:
            raise self._error(
                pos, f"rule <{self.rule_name}> has more than 2^62 productions "
                "(codons are 64-bit integers, so most could never be chosen)",
            )

    def _close_rule(self) -> None:
        if self.rule_pos < 0:
            return
        if self.listed:
            self.segments.append(Listed(tuple(self.listed)))
            self.listed = []
        line, column = self.lines.at(self.rule_pos)
        rule = Rule(self.rule_name, Choices(tuple(self.segments)), line, column)
        self.segments, self.total = [], 0
        first = self.seen.setdefault(rule.name, rule)
        if first is not rule and self.duplicate is None:
            self.duplicate = self._error(
                self.rule_pos, f"duplicate rule <{rule.name}> (first defined at line {first.line})"
            )
        self.rules.append(rule)

    def _alternative(self, rule: str, raw: _Raw, pos: int) -> Alternative | Grid:
        middle = raw[1] if len(raw) == 3 and raw[0][0] == raw[2][0] == "WS" else None
        if middle is not None and middle[0] == "TEXT" and not middle[1].startswith("RANGE("):
            line, column = self.lines.at(middle[2])  # ` word `: the common case, made fast
            return Alternative((Terminal(middle[1]),), line, column)
        tokens = _trim(raw)
        if not tokens:
            raise self._error(pos, f"empty alternative in <{rule}> (write '' for the empty string)")
        kind, value, start = tokens[0]
        special = [t for t in tokens if t[0] in ("GE_RANGE", "RANGE")]
        if special:
            if len(tokens) > 1:
                what = "GE_RANGE" if special[0][0] == "GE_RANGE" else "RANGE(...)"
                raise self._error(
                    special[0][2], f"{what} must be the whole alternative in <{rule}>"
                )
            return self._range(value, start) if kind == "RANGE" else self._ge_range(value, start)
        if kind == "TEXT" and value.startswith("RANGE("):
            raise self._error(
                start, "malformed RANGE: expected RANGE(start, stop, step) closed on the same line"
            )
        line, column = self.lines.at(start)
        return Alternative(_symbols(tokens, self.lines), line, column)

    def _range(self, token: str, pos: int) -> Grid:
        inner = token[token.index("(") + 1 : -1]
        texts = [part.strip() for part in inner.split(",")]
        if len(texts) != 3:
            raise self._error(
                pos, f"RANGE needs 3 numbers (start, stop, step), got {len(texts)}: {token!r}"
            )
        start, stop, step = (self._number(pos, part) for part in texts)
        if step <= 0:
            raise self._error(pos, f"RANGE step must be > 0, got {texts[2]}")
        if stop <= start:
            raise self._error(
                pos, f"RANGE stop must be greater than start, got start {texts[0]}, stop {texts[1]}"
            )
        count = math.ceil((Fraction(stop) - Fraction(start)) / Fraction(step))
        if count > MAX_PRODUCTIONS:
            raise self._error(
                pos, f"{token} has about 10^{len(str(count)) - 1} points, more than a rule may "
                "hold (2^62: codons are 64-bit integers); use a coarser step",
            )
        line, column = self.lines.at(pos)
        return Grid(start, step, count, line, column)

    def _number(self, pos: int, text: str) -> Decimal:
        try:
            value = Decimal(text)
        except InvalidOperation:
            value = Decimal("nan")
        if not value.is_finite() or "_" in text:
            raise self._error(pos, f"RANGE argument {text!r} is not a decimal number")
        if len(value.as_tuple().digits) > _MAX_DIGITS or abs(value.adjusted()) > _MAX_DIGITS:
            raise self._error(
                pos, f"RANGE argument {text[:20]!r}... has more than {_MAX_DIGITS} digits or "
                f"an exponent beyond ±{_MAX_DIGITS}",
            )
        return value

    def _ge_range(self, token: str, pos: int) -> Grid:
        key = token.split(":", 1)[1]
        if key.isdigit():
            where = f"{self._error(pos, '').where}: GE_RANGE:{key[:20]}"
            count = check_int(where, decimal_int(key), high=MAX_PRODUCTIONS, error=GrammarError)
        else:
            count = self._binding(pos, key)
        if count < 1:
            raise self._error(pos, f"GE_RANGE:{key} is empty (needs at least 1 value)")
        line, column = self.lines.at(pos)
        return Grid(Decimal(0), Decimal(1), count, line, column)

    def _binding(self, pos: int, key: str) -> int:
        if not key:
            raise self._error(pos, "GE_RANGE: needs a number or a name")
        for candidate in (key, *KNOWN_BINDINGS.get(key, ())):
            if candidate in self.bindings:
                where = f"{self._error(pos, '').where}: GE_RANGE:{key}: binding {candidate}"
                return check_int(
                    where, self.bindings[candidate], high=MAX_PRODUCTIONS, error=GrammarError
                )
        if key in KNOWN_BINDINGS:
            raise self._error(
                pos, f"GE_RANGE:{key} needs a value: bind {key} (e.g. --define {key}=4)"
            )
        known = ", ".join(KNOWN_BINDINGS)
        raise self._error(
            pos, f"unknown GE_RANGE name {key!r} (known: {known}; or bind it with --define)"
        )


def decimal_int(digits: str) -> int:
    """A decimal integer however long (``int`` refuses more than 4 300 digits).

    A long one only has to compare as too large and say its size, so it stands in as the
    power of ten with as many digits.
    """
    digits = digits.lstrip("0") or "0"
    return int(digits) if len(digits) <= 100 else 10 ** (len(digits) - 1)


def _trim(raw: _Raw) -> _Raw:
    start, stop = 0, len(raw)
    while start < stop and raw[start][0] == "WS":
        start += 1
    while stop > start and raw[stop - 1][0] == "WS":
        stop -= 1
    return raw[start:stop]


def _unquote(body: str) -> str:
    return re.sub(r"\\(.)", lambda m: _UNQUOTE.get(m.group(1), m.group(0)), body)


def _pieces(tokens: Iterable[Tok], lines: Lines) -> Iterator[Symbol]:
    """Each token as a symbol; runs of whitespace (split by comments) are merged first."""
    pending = ""
    for kind, value, pos in tokens:
        if kind == "WS":
            pending += value
            continue
        if pending:
            breaks = pending.count("\n")
            yield Terminal("\n" * breaks if breaks else pending.replace("\r", ""))
            pending = ""
        if kind == "NONTERMINAL":
            line, column = lines.at(pos)
            yield NonTerminal(value[1:-1], line, column)
        elif kind == "QUOTED":
            yield Terminal(_unquote(value[1:-1]))
        elif kind == "ESCAPE":
            yield Terminal(_UNQUOTE[value[1]])
        else:
            yield Terminal(value)


def _symbols(tokens: Iterable[Tok], lines: Lines) -> tuple[Symbol, ...]:
    out: list[Symbol] = []
    for piece in _pieces(tokens, lines):
        if isinstance(piece, Terminal):
            if not piece.text:
                continue
            if out and isinstance(out[-1], Terminal):
                out[-1] = Terminal(out[-1].text + piece.text)
                continue
        out.append(piece)
    return tuple(out)
