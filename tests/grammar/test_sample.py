"""Random phenotypes for grammar authors: valid, depth-bounded, reproducible."""

from __future__ import annotations

import re

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.grammar import loads

NONTERMINAL = re.compile(r"<[^<>|\s'\"#]+>")
TREE = loads(
    "<t> ::= if <c> then <t> else <t> | leaf\n"
    "<c> ::= lt(x[<i>], <k>)\n<i> ::= GE_RANGE:3\n<k> ::= RANGE(-1, 1, 0.25)\n"
)


def depth_of(grammar_text: str) -> int:
    """Nesting depth of the parenthesised phenotypes of NEST."""
    depth = best = 0
    for char in grammar_text:
        depth += char == "("
        depth -= char == ")"
        best = max(best, depth)
    return best


NEST = loads("<e> ::= (<e>) | (<e><e>) | x\n")


def test_sampling_is_reproducible_from_the_seed() -> None:
    def draw(seed: int) -> list[str]:
        rng = np.random.default_rng(np.random.SeedSequence(seed))
        return [TREE.sample(rng) for _ in range(20)]

    assert draw(1) == draw(1)
    assert draw(1) != draw(2)


def test_sampled_genotype_maps_to_the_sampled_phenotype() -> None:
    rng = np.random.default_rng(3)
    genotype = TREE.sample_genotype(rng, max_depth=9)
    mapped = TREE.map(genotype)
    assert mapped is not None and mapped.used == len(genotype)


@settings(max_examples=120, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), max_depth=st.integers(1, 14))
def test_samples_are_complete_and_within_the_depth_bound(seed: int, max_depth: int) -> None:
    rng = np.random.default_rng(seed)
    text = NEST.sample(rng, max_depth=max_depth)
    assert not NONTERMINAL.search(text)
    # derivation depth d gives at most d - 1 nested parentheses
    assert depth_of(text) <= max(max_depth - 1, 0)


def test_depth_bound_is_reached_and_not_exceeded() -> None:
    rng = np.random.default_rng(11)
    depths = {depth_of(NEST.sample(rng, max_depth=6)) for _ in range(400)}
    assert max(depths) == 5
    assert 0 in depths


def test_too_small_a_bound_gives_the_shallowest_derivation() -> None:
    grammar = loads("<s> ::= [<a>]\n<a> ::= [<b>] | [<a>]\n<b> ::= x | y\n")
    rng = np.random.default_rng(0)
    for _ in range(20):
        assert grammar.sample(rng, max_depth=1) in ("[[x]]", "[[y]]")


def test_uniform_choice_reaches_every_alternative() -> None:
    grammar = loads("<a> ::= p | q | RANGE(0, 3, 1)\n")
    rng = np.random.default_rng(5)
    assert {grammar.sample(rng) for _ in range(300)} == {"p", "q", "0", "1", "2"}


def test_deep_sampling_needs_no_recursion() -> None:
    grammar = loads("<e> ::= (<e>) | (<e>)\n  | x\n")
    rng = np.random.default_rng(2)
    longest = max(len(grammar.sample(rng, max_depth=5000)) for _ in range(30))
    assert longest > 1
