"""The tokens of ``bnf.lark`` in one linear pass, with Lark kept as the judge of syntax.

The dialect's token structure is regular: ``WS* (RULE_HEAD item* (PIPE item*)*)*`` where an
item is any token but ``RULE_HEAD``, ``PIPE`` and ``BAD_HEAD``.  Lark's LALR parser, building
a tree with positions, spends about 20 µs a token on it, so a 150 000-alternative rule took
minutes; this scanner matches the very same terminals (taken from the compiled Lark grammar,
tried in the order Lark's basic lexer tries them) in one ``finditer`` and yields plain
tuples with offsets (``Lines`` turns an offset into a line and column on demand).  Anything
the structure above does not allow raises :class:`Malformed`; the caller then lets Lark's
parser word the error, so every syntax message still comes from ``bnf.lark``.
"""

from __future__ import annotations

import bisect
import functools
import re
from collections.abc import Iterator
from importlib import resources

from lark import Lark, Token

__all__ = ["Lines", "Malformed", "Tok", "alternatives", "parser"]


class _KeepBadHead:
    """Postlexer that only keeps the ``BAD_HEAD`` terminal alive for the parser to reject.

    Lark drops terminals no rule uses; this one is meant to be unexpected everywhere, so
    the mistake surfaces as a parse error at the right place.
    """

    always_accept = ("BAD_HEAD",)

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        return stream


@functools.cache
def parser() -> Lark:
    """The LALR parser of ``bnf.lark``: the reference for what is a syntax error."""
    text = resources.files("dtcc.grammar").joinpath("bnf.lark").read_text(encoding="utf-8")
    return Lark(
        text, parser="lalr", lexer="basic", propagate_positions=True,
        maybe_placeholders=False, postlex=_KeepBadHead(),
    )


Tok = tuple[str, str, int]
"""A token: Lark's terminal name, its text, and its offset in the text."""


class Lines:
    """Line and column (1-based, as Lark counts them) of an offset, by bisection."""

    def __init__(self, text: str) -> None:
        self.starts = [0, *(found.end() for found in re.finditer("\n", text))]

    def at(self, pos: int) -> tuple[int, int]:
        """``(line, column)`` of offset ``pos``."""
        line = bisect.bisect_right(self.starts, pos)
        return line, pos - self.starts[line - 1] + 1


class Malformed(Exception):
    """The text is not in the dialect from offset ``pos`` on; Lark's parser says why.

    ``in_rules`` tells whether a rule head came before ``pos`` (the parser is then inside
    a rule, where only ``BAD_HEAD`` or an unlexable character can be wrong).
    """

    def __init__(self, pos: int, in_rules: bool) -> None:
        super().__init__(pos)
        self.pos, self.in_rules = pos, in_rules


@functools.cache
def _scanner() -> tuple[re.Pattern[str], frozenset[str]]:
    """One alternation of Lark's terminals, in its basic lexer's order, and the ignored ones."""
    lark = parser()
    terminals = sorted(
        lark.terminals,
        key=lambda t: (-t.priority, -t.pattern.max_width, -len(t.pattern.value), t.name),
    )
    pattern = "|".join(f"(?P<{t.name}>{t.pattern.to_regexp()})" for t in terminals)
    return re.compile(pattern), frozenset(lark.ignore_tokens)


def alternatives(text: str) -> Iterator[tuple[Tok | None, int, list[Tok]]]:
    """Each alternative's tokens in file order, checked against the dialect's structure.

    Yields ``(head, pos, tokens)``: ``head`` is the ``RULE_HEAD`` token when the
    alternative is its rule's first (else ``None``), ``pos`` where an empty one is
    reported (after ``::=``, or at its ``|``), ``tokens`` its non-ignored tokens, the
    surrounding whitespace included.  Grouping here, not token by token in the caller,
    keeps the per-token cost to a regex step and a tuple.

    Raises:
        Malformed: at the first character no terminal matches, a ``BAD_HEAD``, or a token
            other than whitespace before the first rule head.
    """
    pattern, ignored = _scanner()
    pos, alt_pos = 0, -1  # alt_pos stays -1 until the first rule head
    head: Tok | None = None
    raw: list[Tok] = []
    for found in pattern.finditer(text):
        start = found.start()
        if start != pos:
            raise Malformed(pos, alt_pos >= 0)
        kind = found.lastgroup or ""
        pos = found.end()
        if kind in ignored:
            continue
        if kind == "RULE_HEAD" or kind == "PIPE":
            if alt_pos >= 0:
                yield head, alt_pos, raw
            elif kind == "PIPE":
                raise Malformed(start, False)
            head = (kind, found.group(), start) if kind == "RULE_HEAD" else None
            alt_pos, raw = (pos if head else start), []
        elif kind == "BAD_HEAD" or (alt_pos < 0 and kind != "WS"):
            raise Malformed(start, alt_pos >= 0)
        elif alt_pos >= 0:
            raw.append((kind, found.group(), start))
    if pos != len(text):
        raise Malformed(pos, alt_pos >= 0)
    if alt_pos >= 0:
        yield head, alt_pos, raw
