"""Whole-grammar checks and statistics: minimum depths, expected codons, warnings."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dtcc.errors import GrammarError
from dtcc.grammar import GrammarWarning, loads


@pytest.mark.parametrize(
    ("text", "depth"),
    [
        ("<a> ::= x\n", 1),
        ("<s> ::= <a>\n<a> ::= x\n", 2),
        ("<e> ::= (<e>) | <v>\n<v> ::= x\n", 2),
        ("<s> ::= <a> <b>\n<a> ::= x\n<b> ::= <a> | <b> y\n", 3),
        ("<s> ::= <s> <s> | <a>\n<a> ::= <b>\n<b> ::= <c> | z\n<c> ::= q\n", 3),
        ("<s> ::= <s> <s> | <a>\n<a> ::= <b>\n<b> ::= <c>\n<c> ::= q\n", 4),
        ("<c> ::= RANGE(0, 1, 0.1)\n", 1),
    ],
)
def test_min_depth_of_the_start_symbol(text: str, depth: int) -> None:
    grammar = loads(text)
    assert grammar.stats().min_depth == depth
    assert grammar.min_depth(grammar.start) == depth


def test_min_depth_of_every_rule() -> None:
    grammar = loads("<s> ::= <a> | <s> x\n<a> ::= (<b>)\n<b> ::= y\n")
    assert [grammar.min_depth(r) for r in ("s", "a", "b")] == [3, 2, 1]


def test_counts_include_grid_points() -> None:
    stats = loads("<a> ::= x | <c>\n<c> ::= RANGE(0, 1, 0.1) | GE_RANGE:3\n").stats()
    assert (stats.rules, stats.alternatives) == (2, 2 + 10 + 3)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("<e> ::= x | (<e>+<e>) | y | z\n", 2.0),  # 1 / (1 - 2/4)
        ("<s> ::= <a> <a>\n<a> ::= x | y\n", 3.0),
        ("<e> ::= x | y | (<e> <o> <e>)\n<o> ::= + | -\n", 4.0),
        ("<a> ::= x | <a> | <a>\n", 3.0),  # 1 / (1 - 2/3)
    ],
)
def test_expected_codons_solve_the_branching_process(text: str, expected: float) -> None:
    assert loads(text).stats().expected_codons == pytest.approx(expected)


@pytest.mark.parametrize(
    "text",
    [
        "<e> ::= x | (<e>,<e>)\n",  # critical: mean offspring exactly 1
        "<e> ::= (<e>,<e>,<e>) | x\n",  # supercritical
        "<t> ::= if <a> | leaf\n<a> ::= <t> <t>\n",
    ],
)
def test_expected_codons_are_infinite_when_trees_are_not_subcritical(text: str) -> None:
    assert math.isinf(loads(text).stats().expected_codons)


def test_expected_codons_without_unit_consumption() -> None:
    grammar = loads("<s> ::= <a>\n<a> ::= x | y\n")
    assert grammar.stats().expected_codons == pytest.approx(2.0)
    assert grammar.stats(consume_unit=False).expected_codons == pytest.approx(1.0)


def test_expected_codons_match_the_mapper_on_random_genotypes() -> None:
    grammar = loads("<e> ::= x | y | (<e> <o> <e>)\n<o> ::= + | -\n")
    rng = np.random.default_rng(np.random.SeedSequence(7))
    used = []
    for genotype in rng.integers(0, 40_000, size=(4000, 400)):
        mapped = grammar.map(genotype)
        assert mapped is not None
        used.append(mapped.used)
    assert float(np.mean(used)) == pytest.approx(grammar.stats().expected_codons, rel=0.08)


def test_unused_rules_and_unit_productions_are_warnings() -> None:
    grammar = loads("<s> ::= <a> | x\n<a> ::= y\n<dead> ::= p | q\n", name="w.bnf")
    assert grammar.warnings == (
        GrammarWarning(
            "w.bnf:2:1",
            "unit production: <a> has one alternative, so expanding it consumes a codon "
            "for nothing",
        ),
        GrammarWarning("w.bnf:3:1", "rule <dead> is never used (unreachable from <s>)"),
    )
    assert str(grammar.warnings[1]) == "w.bnf:3:1: rule <dead> is never used (unreachable from <s>)"


def test_clean_grammar_has_no_warnings() -> None:
    assert loads("<e> ::= x | (<e>)\n").warnings == ()


def test_a_terminating_start_does_not_excuse_an_endless_rule() -> None:
    with pytest.raises(GrammarError, match=r"^<string>:2:1: rule <b> can never terminate"):
        loads("<a> ::= <b> | x\n<b> ::= <b> y\n")


def test_recursion_through_a_grid_rule_terminates() -> None:
    grammar = loads("<a> ::= <a> <c> | <c>\n<c> ::= RANGE(0, 2, 1)\n")
    assert grammar.stats().min_depth == 2


def test_checks_scale_to_long_rule_chains() -> None:
    n = 400
    text = "".join(f"<r{i}> ::= <r{i + 1}> | (<r{i}>)\n" for i in range(n)) + f"<r{n}> ::= x\n"
    grammar = loads(text)
    assert grammar.stats().min_depth == n + 1
    assert grammar.map([0] * (n + 1)) is not None


def _dense_expected_codons(text: str) -> float:
    """The whole-grammar dense solve the cycle-by-cycle analysis replaced (the oracle)."""
    grammar = loads(text)
    names = list(grammar.rules)
    index = {name: i for i, name in enumerate(names)}
    matrix = np.zeros((len(names), len(names)))
    for name, rule in grammar.rules.items():
        for alternative in rule.choices.listed:
            for ref in alternative.nonterminals:
                matrix[index[name], index[ref.name]] += 1.0 / len(rule.choices)
    reach = [index[grammar.start]]
    seen = set(reach)
    while reach:
        for j in np.flatnonzero(matrix[reach.pop()]):
            if int(j) not in seen:
                seen.add(int(j))
                reach.append(int(j))
    keep = sorted(seen)
    sub = matrix[np.ix_(keep, keep)]
    if max(abs(np.linalg.eigvals(sub))) >= 1.0 - 1e-9:
        return math.inf
    solution = np.linalg.solve(np.eye(len(keep)) - sub, np.ones(len(keep)))
    return float(solution[keep.index(index[grammar.start])])


def test_expected_codons_agree_with_a_dense_solve_on_random_grammars() -> None:
    rng = np.random.default_rng(5)
    compared = 0
    for _ in range(300):
        k = int(rng.integers(1, 8))
        rules = []
        for r in range(k):
            alternatives = [
                " ".join(f"<r{rng.integers(k)}>" if rng.random() < 0.35 else "x"
                         for _ in range(int(rng.integers(1, 4))))
                for _ in range(int(rng.integers(1, 5)))
            ]
            rules.append(f"<r{r}> ::= " + " | ".join(alternatives) + "\n")
        text = "".join(rules)
        try:
            expected = _dense_expected_codons(text)
        except GrammarError:
            continue
        got = loads(text).stats().expected_codons
        if math.isinf(expected):
            assert math.isinf(got), text
        else:
            assert got == pytest.approx(expected, rel=1e-9), text
        compared += 1
    assert compared > 150


@pytest.mark.parametrize(
    ("text", "fewest"),
    [
        ("<a> ::= x\n", 1),
        ("<s> ::= <a> <a>\n<a> ::= x | y\n", 3),
        ("<e> ::= (<e>+<e>) | <v>\n<v> ::= x | y\n", 2),
        ("<t> ::= if <c> then <t> else <t> | leaf\n<c> ::= <v> < <k>\n<v> ::= a\n<k> ::= 1\n", 1),
        ("<s> ::= <a> <a> <a>\n<a> ::= <b> <b>\n<b> ::= q | (<a>)\n", 10),
    ],
)
def test_min_codons_is_the_shortest_complete_derivation(text: str, fewest: int) -> None:
    assert loads(text).stats().min_codons == fewest


def test_min_codons_without_unit_consumption() -> None:
    grammar = loads("<s> ::= <a>\n<a> ::= x | y\n")
    assert (grammar.stats().min_codons, grammar.stats(consume_unit=False).min_codons) == (2, 1)
