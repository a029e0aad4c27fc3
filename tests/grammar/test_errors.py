"""Malformed grammars: every error is one exact line, ``file:line:column: what``."""

from __future__ import annotations

from pathlib import Path

import pytest

from dtcc.errors import DtccError, GrammarError
from dtcc.grammar import load, loads

BAD = Path(__file__).parent / "bad"
CASES = sorted(BAD.glob("*.bnf"))


def test_the_corpus_is_large_enough() -> None:
    assert len(CASES) >= 30
    assert all(case.with_suffix(".expected").exists() for case in CASES)


@pytest.mark.parametrize("case", CASES, ids=[c.stem for c in CASES])
def test_bad_grammar_fails_with_its_exact_line(case: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    expected = case.with_suffix(".expected").read_text(encoding="utf-8").rstrip("\n")
    monkeypatch.chdir(BAD)
    with pytest.raises(GrammarError) as info:
        load(case.name)
    message = str(info.value)
    assert message == expected
    assert "\n" not in message
    assert info.value.where.startswith(f"{case.name}:")
    assert isinstance(info.value, DtccError)


def test_loads_names_the_source_in_errors() -> None:
    with pytest.raises(GrammarError, match=r"^my\.bnf:2:9: undefined nonterminal <z>"):
        loads("<a> ::= <b>\n<b> ::= <z>\n", name="my.bnf")


def test_default_name_is_string() -> None:
    with pytest.raises(GrammarError, match=r"^<string>:1:1: no rules"):
        loads("")


def test_unreadable_file_is_a_grammar_error(tmp_path: Path) -> None:
    missing = tmp_path / "nope.bnf"
    with pytest.raises(GrammarError, match="cannot read grammar") as info:
        load(missing)
    assert info.value.where == str(missing)


def test_non_utf8_file_is_a_grammar_error(tmp_path: Path) -> None:
    path = tmp_path / "latin.bnf"
    path.write_bytes(b"<a> ::= caf\xe9\n")
    with pytest.raises(GrammarError, match=r"not UTF-8 text \(byte 11\)"):
        load(path)


@pytest.mark.parametrize("value", [0, -3])
def test_binding_must_give_a_non_empty_range(value: int) -> None:
    with pytest.raises(GrammarError, match=r"^<string>:1:9: GE_RANGE:n_inputs is empty"):
        loads("<a> ::= GE_RANGE:n_inputs\n", bindings={"n_inputs": value})


@pytest.mark.parametrize("value", [2.5, "4", True])
def test_binding_must_be_an_integer(value: object) -> None:
    with pytest.raises(GrammarError, match="binding n_inputs: must be an integer"):
        loads("<a> ::= GE_RANGE:n_inputs\n", bindings={"n_inputs": value})  # type: ignore[dict-item]


def test_positions_count_from_one_after_comments_and_blank_lines() -> None:
    text = "# header\n\n<a> ::= x\n   | <b>   # comment\n"
    with pytest.raises(GrammarError, match=r"^<string>:4:6: undefined nonterminal <b>"):
        loads(text)


def test_crlf_files_report_the_same_positions() -> None:
    with pytest.raises(GrammarError, match=r"^<string>:2:9: undefined nonterminal <c>"):
        loads("<a> ::= <b>\r\n<b> ::= <c>\r\n")


def test_range_with_underscore_digits_is_rejected() -> None:
    with pytest.raises(GrammarError, match="RANGE argument '1_0' is not a decimal number"):
        loads("<a> ::= RANGE(0, 1_0, 1)\n")
