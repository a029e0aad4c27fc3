"""The dialect: what terminal text each construct becomes, and where it was written."""

from __future__ import annotations

from decimal import Decimal

import pytest

from dtcc.grammar import Alternative, Grid, NonTerminal, Terminal, loads


def alts(text: str, rule: str | None = None) -> list[tuple[object, ...]]:
    grammar = loads(text)
    choices = grammar.rules[rule or grammar.start].choices
    return [a.symbols for a in choices]


def test_terminals_keep_inner_spaces_and_trim_around_pipes() -> None:
    assert alts("<a> ::=   if  x   |   y z  \n") == [
        (Terminal("if  x"),), (Terminal("y z"),)
    ]


def test_terminals_between_nonterminals_keep_their_spaces() -> None:
    got = alts("<a> ::= if <b> then <b>\n<b> ::= x\n")
    assert got == [(Terminal("if "), NonTerminal("b"), Terminal(" then "), NonTerminal("b"))]


def test_quotes_hold_pipes_angles_and_hashes_and_are_dropped() -> None:
    got = alts("<a> ::= '|' | \"<x>\" | 'a # b' | x' 'y\n")
    assert got == [(Terminal("|"),), (Terminal("<x>"),), (Terminal("a # b"),), (Terminal("x y"),)]


def test_quoted_spaces_at_the_ends_survive_trimming() -> None:
    assert alts("<a> ::= ' x ' | \" \"\n") == [(Terminal(" x "),), (Terminal(" "),)]


def test_empty_quotes_are_the_empty_string() -> None:
    assert alts("<a> ::= '' | x\n") == [(), (Terminal("x"),)]


def test_escapes_inside_and_outside_quotes() -> None:
    got = alts("<a> ::= a\\nb | 'c\\td' | \\\\ | 'it\\'s' | x\\y\n")
    assert got == [
        (Terminal("a\nb"),), (Terminal("c\td"),), (Terminal("\\"),), (Terminal("it's"),),
        (Terminal("x\\y"),),
    ]


def test_comments_end_at_the_line_and_not_inside_quotes() -> None:
    text = "# top\n<a> ::= x # one\n  | 'y#z' # two\n# between\n<b> ::= w\n"
    grammar = loads(text)
    assert [a.symbols for a in grammar.rules["a"].choices] == [(Terminal("x"),), (Terminal("y#z"),)]
    assert list(grammar.rules) == ["a", "b"]


def test_rule_runs_across_lines_until_the_next_head() -> None:
    text = "<a> ::= x\n   | y\n\n   | <b>\n<b>\n   ::= z\n"
    grammar = loads(text)
    assert len(grammar.rules["a"].choices) == 3
    assert [a.symbols for a in grammar.rules["b"].choices] == [(Terminal("z"),)]


def test_inner_line_break_keeps_the_break_and_drops_indentation() -> None:
    assert alts("<a> ::= if x\n        then y\n") == [(Terminal("if x\nthen y"),)]


def test_a_lone_less_than_is_literal_text_like_ponyge2() -> None:
    assert alts("<a> ::= x < 3 | x <= 3 | a<<b> | >\n<b> ::= q\n") == [
        (Terminal("x < 3"),), (Terminal("x <= 3"),), (Terminal("a<"), NonTerminal("b")),
        (Terminal(">"),),
    ]


def test_first_rule_is_the_start_symbol() -> None:
    assert loads("<z> ::= <a>\n<a> ::= x\n").start == "z"


def test_positions_of_rules_alternatives_and_references() -> None:
    grammar = loads("\n<a> ::= x\n    | y <b>\n<b> ::= q\n")
    rule = grammar.rules["a"]
    assert (rule.line, rule.column) == (2, 1)
    second = rule.choices[1]
    assert (second.line, second.column) == (3, 7)
    ref = second.symbols[1]
    assert isinstance(ref, NonTerminal) and (ref.line, ref.column) == (3, 9)


def test_positions_take_no_part_in_equality() -> None:
    assert Alternative((Terminal("x"),), 1, 1) == Alternative((Terminal("x"),), 9, 9)
    assert loads("<a> ::= x\n").rules["a"] == loads("\n\n  <a> ::= x\n").rules["a"]


def test_ge_range_literal_expands_to_zero_to_n_minus_one() -> None:
    grammar = loads("<a> ::= GE_RANGE:4\n")
    assert [a.text() for a in grammar.rules["a"].choices] == ["0", "1", "2", "3"]


@pytest.mark.parametrize(
    ("name", "bindings", "n"),
    [
        ("n_inputs", {"n_inputs": 3}, 3),
        ("n_actions", {"n_actions": 2}, 2),
        ("n_classes", {"n_classes": 5}, 5),
        ("dataset_n_vars", {"n_inputs": 6}, 6),
        ("dataset_n_vars", {"dataset_n_vars": 7, "n_inputs": 6}, 7),
        ("dataset_n_is", {"n_inputs": 2}, 2),
        ("dataset_n_os", {"n_classes": 4}, 4),
        ("dataset_n_os", {"n_actions": 3}, 3),
        ("my_own", {"my_own": 9}, 9),
    ],
)
def test_ge_range_names_are_bound(name: str, bindings: dict[str, int], n: int) -> None:
    grammar = loads(f"<a> ::= GE_RANGE:{name}\n", bindings=bindings)
    assert len(grammar.rules["a"].choices) == n


def test_ranges_mix_with_written_alternatives_in_order() -> None:
    grammar = loads("<a> ::= x | GE_RANGE:2 | y | RANGE(0.5, 1, 0.25)\n")
    assert [a.text() for a in grammar.rules["a"].choices] == ["x", "0", "1", "y", "0.5", "0.75"]


@pytest.mark.parametrize(
    ("args", "texts"),
    [
        ("-4.8, 4.8, 0.5", ["-4.8", "-4.3", "-3.8"]),
        ("-1, 1, 0.001", ["-1", "-0.999", "-0.998"]),
        ("0, 1, 0.1", ["0", "0.1", "0.2"]),
        ("-0.3, 0.3, 0.1", ["-0.3", "-0.2", "-0.1", "0", "0.1", "0.2"]),
        ("1e1, 40, 1e1", ["10", "20", "30"]),
        ("+0.5, 1.25, .25", ["0.5", "0.75", "1"]),
    ],
)
def test_range_points_print_as_the_shortest_decimal(args: str, texts: list[str]) -> None:
    choices = loads(f"<c> ::= RANGE({args})\n").rules["c"].choices
    assert [a.text() for a in choices][: len(texts)] == texts


@pytest.mark.parametrize(
    ("args", "n", "last"),
    [
        ("-4.8, 4.8, 0.5", 20, "4.7"),
        ("-1, 1, 0.001", 2000, "0.999"),
        ("-1, 1.0005, 0.001", 2001, "1"),
        ("0, 1, 0.3", 4, "0.9"),
        ("0, 0.9, 0.3", 3, "0.6"),
        ("-0.418, 0.418, 0.01", 84, "0.412"),
    ],
)
def test_range_is_half_open_with_ceil_count(args: str, n: int, last: str) -> None:
    choices = loads(f"<c> ::= RANGE({args})\n").rules["c"].choices
    assert len(choices) == n
    assert choices[n - 1].text() == last
    assert choices[-1].text() == last
    with pytest.raises(IndexError):
        choices[n]


def test_range_is_lazy() -> None:
    grammar = loads("<c> ::= RANGE(0, 1000000000, 0.001)\n")
    (segment,) = grammar.rules["c"].choices.segments
    assert isinstance(segment, Grid)
    assert segment.count == 10**12
    assert segment.value(10**12 - 1) == Decimal("999999999.999")
    assert grammar.map([10**12 - 1]) is not None
    assert grammar.map([10**12 - 1]).phenotype == "999999999.999"  # type: ignore[union-attr]


def test_range_with_spaces_before_the_parenthesis() -> None:
    assert [a.text() for a in loads("<c> ::= RANGE (0, 2, 1)\n").rules["c"].choices] == ["0", "1"]


def test_bom_is_ignored() -> None:
    assert loads("\ufeff<a> ::= x\n").start == "a"


def test_sha256_of_text() -> None:
    import hashlib

    text = "<a> ::= x\n"
    assert loads(text).sha256 == hashlib.sha256(text.encode()).hexdigest()
