"""Algorithm 2: leftmost expansion, ``codon % n``, invalid when the codons run out."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.grammar import Mapping, loads
from tests.grammar.reference import reference_map

EXPR = loads(
    "<e> ::= (<e> <op> <e>) | <v>\n"
    "<op> ::= + | -\n"
    "<v> ::= x | y | RANGE(0, 1, 0.5)\n"
)
UNIT = loads("<s> ::= [<a>]\n<a> ::= <b> | <s>\n<b> ::= k\n")


def test_each_codon_chooses_modulo_the_rule_size() -> None:
    # <e> 0: (<e> <op> <e>) | <e> 1: <v> | <v> 0: x | <op> 3 % 2: - | <e> 3 % 2: <v>
    # | <v> 7 % 4: 0.5 (x, y, 0, 0.5)
    assert EXPR.map([0, 1, 0, 3, 3, 7]) == Mapping("(x - 0.5)", 6, 0)


def test_unused_codons_are_left_and_counted_out() -> None:
    assert EXPR.map([1, 1, 7, 7, 7]) == Mapping("y", 2, 0)


def test_genotype_that_runs_out_is_invalid() -> None:
    assert EXPR.map([0, 1, 0]) is None
    assert EXPR.map([]) is None


def test_wrapping_rereads_from_the_first_codon() -> None:
    assert EXPR.map([0, 1]) is None
    # 0 (<e> <op> <e>), 1 <v>, [wrap] 0 x, 1 -, then <e> needs a third pass
    assert EXPR.map([0, 1], max_wraps=1) is None
    assert EXPR.map([1, 1], max_wraps=3) == Mapping("y", 2, 0)
    # (<e> <op> <e>), <v>, y, -, <v>, [wrap] x
    assert EXPR.map([0, 1, 1, 1, 1], max_wraps=1) == Mapping("(y - x)", 6, 1)


def test_wrapping_an_empty_genotype_is_still_invalid() -> None:
    assert EXPR.map([], max_wraps=5) is None


def test_unit_rules_consume_a_codon_by_default() -> None:
    # <s> reads 0, <a> reads 0 -> <b>, <b> reads 0 -> k
    assert UNIT.map([0, 0, 0]) == Mapping("[k]", 3, 0)
    assert UNIT.map([0, 0]) is None


def test_consume_unit_false_skips_single_alternative_rules() -> None:
    assert UNIT.map([0], consume_unit=False) == Mapping("[k]", 1, 0)
    assert UNIT.map([1, 0], consume_unit=False) == Mapping("[[k]]", 2, 0)


def test_numpy_arrays_and_tuples_map_like_lists() -> None:
    genotype = [0, 1, 0, 3, 3, 7]
    expected = EXPR.map(genotype)
    assert EXPR.map(tuple(genotype)) == expected
    assert EXPR.map(np.array(genotype, dtype=np.int64)) == expected
    assert EXPR.map(np.array(genotype, dtype=np.uint16)) == expected


def test_phenotype_is_a_plain_str_even_from_numpy_codons() -> None:
    mapped = EXPR.map(np.array([1, 2], dtype=np.int32))
    assert mapped is not None and type(mapped.phenotype) is str and type(mapped.used) is int


def test_deep_recursion_maps_without_recursion_error() -> None:
    deep = loads("<s> ::= (<s>) | x\n")
    genotype = [0] * 10_000 + [1]
    mapped = deep.map(genotype)
    assert mapped is not None
    assert mapped.used == 10_001
    assert mapped.phenotype == "(" * 10_000 + "x" + ")" * 10_000


def test_deep_right_recursion_with_many_pending_symbols() -> None:
    chain = loads("<l> ::= <i>, <l> | <i>\n<i> ::= GE_RANGE:10\n")
    genotype = [0, 3] * 10_000 + [1, 9]
    mapped = chain.map(genotype)
    assert mapped is not None and mapped.phenotype == "3, " * 10_000 + "9"


genotypes = st.lists(st.integers(min_value=0, max_value=2**40), max_size=60)


@settings(max_examples=150, deadline=None)
@given(genotype=genotypes, wraps=st.integers(0, 2), consume=st.booleans())
def test_compiled_mapper_agrees_with_the_rewriting_oracle(
    genotype: list[int], wraps: int, consume: bool
) -> None:
    for grammar in (EXPR, UNIT):
        got = grammar.map(genotype, max_wraps=wraps, consume_unit=consume)
        want = reference_map(grammar, genotype, wraps, consume)
        assert (got is None) == (want is None)
        if got is not None:
            assert (got.phenotype, got.used, got.wraps) == want


@settings(max_examples=100, deadline=None)
@given(genotype=genotypes)
def test_used_never_exceeds_the_genotype_without_wrapping(genotype: list[int]) -> None:
    mapped = EXPR.map(genotype)
    if mapped is not None:
        assert 1 <= mapped.used <= len(genotype)
        assert mapped.wraps == 0
        # the unused tail does not matter
        assert EXPR.map(genotype[: mapped.used]) == mapped


@pytest.mark.parametrize("codon", [0, 1, 2, 40_000, 2**63 - 1, 2**80])
def test_large_codons_are_fine(codon: int) -> None:
    assert EXPR.map([1, 2, codon]) is not None


def test_grammar_pickles_for_worker_processes() -> None:
    import pickle

    grammar = loads("<e> ::= (<e> <op> <e>) | <v>\n<op> ::= + | -\n<v> ::= RANGE(-1, 1, 0.01)\n")
    clone = pickle.loads(pickle.dumps(grammar))
    rng = np.random.default_rng(4)
    for genotype in rng.integers(0, 40_000, size=(50, 60)).tolist():
        assert clone.map(genotype) == grammar.map(genotype)
    assert clone.sha256 == grammar.sha256 and clone.warnings == grammar.warnings
