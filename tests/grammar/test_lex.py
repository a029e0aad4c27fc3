"""The linear scanner agrees with Lark's lexer and parser on what ``bnf.lark`` says.

The loader tokenises with one ``finditer`` over the terminals of ``bnf.lark`` and only runs
Lark's LALR parser to word a syntax error, so these tests pin the two together: the same
tokens at the same positions, and a text is refused exactly when Lark refuses it.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lark import UnexpectedInput

from dtcc.errors import GrammarError
from dtcc.grammar import loads
from dtcc.grammar.lex import Lines, Malformed, alternatives, parser
from dtcc.grammar.parse import _syntax_error
from dtcc.resources import grammar_path

BAD = Path(__file__).parent / "bad"
TEXTS = [
    *(p.read_text(encoding="utf-8") for p in sorted(grammar_path("x").parent.glob("*.bnf"))),
    *(p.read_text(encoding="utf-8") for p in sorted(BAD.glob("*.bnf"))),
    "<a> ::= x\n  <b> := y\n", "  \n<a>\n  ::= 'q|<' # c\n | \"z\" \\n\\t GE_RANGE:3\n",
    "x <a> ::= y\n", "<a> ::= RANGE(0, 1, 0.5) | <b\n", "<a> ::= '\n",
]
# Characters that matter to the dialect, and a little text around them.
PIECES = st.sampled_from([
    "<a>", "<b>", " ::= ", "::=", ":=", "<", ">", "|", " | ", "'", '"', "'q'", "#c", "\\n", "\\",
    " ", "\n", "\t", "\r\n", "x", "y z", "GE_RANGE:2", "GE_RANGE:", "RANGE(0, 1, 0.5)",
    "RANGE(", ")", "<a> ::= ", "\n<b> ::= ", "\n<c> : ", "\n<c> :: ", ":", "\r",
])


def _lark_tokens(text: str) -> list[tuple[str, str, int, int, int]]:
    return [(t.type, str(t), t.start_pos or 0, t.line or 0, t.column or 0)
            for t in parser().lex(text)]


def _our_tokens(text: str) -> list[tuple[str, str, int, int, int]]:
    lines = Lines(text)
    out = []
    for head, at, raw in alternatives(text):
        opener = head or ("PIPE", "|", at)  # an alternative after the first starts at its '|'
        for kind, value, pos in [opener, *raw]:
            out.append((kind, value, pos, *lines.at(pos)))
    return out


def _lark_verdict(text: str) -> str | None:
    """Lark's syntax error for ``text`` as the loader words it, or None if it parses."""
    try:
        parser().parse(text)
    except UnexpectedInput as exc:
        return str(_syntax_error(exc, text, "g"))
    return None


def _check_agreement(text: str) -> None:
    verdict = _lark_verdict(text)
    try:
        ours = _our_tokens(text)
    except Malformed:
        assert verdict is not None, f"scanner refused what Lark parses: {text!r}"
    else:
        assert verdict is None, f"scanner accepted what Lark refuses: {text!r}"
        # Whitespace before the first head is not part of any alternative.
        lark = [t for t in _lark_tokens(text) if ours and t[2] >= ours[0][2]]
        assert ours == lark
    if verdict is not None:
        with pytest.raises(GrammarError) as caught:
            loads(text, name="g")
        assert str(caught.value) == verdict


@pytest.mark.parametrize("text", TEXTS)
def test_scanner_matches_lark_on_known_texts(text: str) -> None:
    _check_agreement(text)


@settings(max_examples=300, deadline=None)
@given(st.lists(PIECES, min_size=1, max_size=14).map("".join))
def test_scanner_matches_lark_on_random_texts(text: str) -> None:
    _check_agreement(text)


@settings(max_examples=100, deadline=None)
@given(st.lists(PIECES, min_size=1, max_size=14).map("".join))
def test_loading_raises_nothing_but_grammar_errors(text: str) -> None:
    try:
        loads(text)
    except GrammarError:
        pass


def test_a_syntax_error_outranks_an_earlier_defect() -> None:
    # As if the whole text were parsed first: the empty alternative on line 1 is not the
    # first thing reported when line 3 is not in the dialect at all.
    with pytest.raises(GrammarError, match=r"^g:3:1: missing '::=' after the rule name"):
        loads("<a> ::= x |\n<b> ::= y\n<c> : z\n", name="g")


def test_duplicate_rules_are_reported_after_local_defects() -> None:
    with pytest.raises(GrammarError, match=r"^g:3:8: empty alternative in <c>"):
        loads("<a> ::= x\n<a> ::= y\n<c> ::= |\n", name="g")
