"""Selection, crossover, mutation, the genotype helpers and the operator registry."""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.errors import ConfigError
from dtcc.ge import (
    CROSSOVER,
    MUTATION,
    REPLACEMENT,
    SELECTION,
    as_population,
    elite_mask,
    no_crossover,
    one_point,
    random_population,
    resolve,
    tournament,
    uniform_mutation,
)


def rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)


# --- genotypes -------------------------------------------------------------------------------


def test_random_population_shape_dtype_range() -> None:
    pop = random_population(50, 20, 3, rng(1))
    assert pop.shape == (50, 20) and pop.dtype == np.int64
    assert set(np.unique(pop).tolist()) == {0, 1, 2}  # whole range, nothing outside


def test_random_population_is_a_function_of_the_generator() -> None:
    a = random_population(4, 8, 40_000, rng(7))
    b = random_population(4, 8, 40_000, rng(7))
    c = random_population(4, 8, 40_000, rng(8))
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_as_population_accepts_lists_and_arrays() -> None:
    got = as_population([[0, 1, 2], [3, 4, 5]], 3, 6, "here")
    assert got.dtype == np.int64 and got.tolist() == [[0, 1, 2], [3, 4, 5]]
    assert as_population(got, 3, 6, "here").tolist() == got.tolist()


@pytest.mark.parametrize(
    ("rows", "message"),
    [
        ([[0, 1]], "2 codons, expected 3"),
        ([[0, 1, 6]], "codon 2 is 6, outside [0, 6)"),
        ([[0, -1, 2]], "codon 1 is -1"),
        ([[0, 1.5, 2]], "not an integer"),
        ([[0, True, 2]], "not an integer"),
        (np.zeros((1, 2), dtype=np.int64), "shape (n, 3)"),
    ],
)
def test_as_population_rejects(rows: object, message: str) -> None:
    with pytest.raises(ConfigError, match="here") as err:
        as_population(rows, 3, 6, "here")  # type: ignore[arg-type]
    assert message in err.value.what


# --- selection -------------------------------------------------------------------------------


def test_tournament_picks_the_best_of_its_documented_draw() -> None:
    fitness = np.array([3.0, 9.0, 1.0, 7.0, 5.0])
    chosen = tournament(fitness, 6, 3, rng(42))
    entrants = rng(42).integers(0, 5, size=(6, 3), dtype=np.int64)  # the documented draw
    for row, winner in zip(entrants, chosen, strict=True):
        assert winner in row
        assert fitness[winner] == fitness[row].max()


def test_tournament_breaks_ties_by_draw_order() -> None:
    fitness = np.zeros(10)
    chosen = tournament(fitness, 8, 4, rng(3))
    entrants = rng(3).integers(0, 10, size=(8, 4), dtype=np.int64)
    assert chosen.tolist() == entrants[:, 0].tolist()


def test_tournament_size_one_is_uniform_and_large_size_is_greedy() -> None:
    fitness = np.arange(20, dtype=np.float64)
    uniform = tournament(fitness, 4000, 1, rng(5))
    assert abs(fitness[uniform].mean() - 9.5) < 0.5
    greedy = tournament(fitness, 100, 60, rng(5))
    assert fitness[greedy].mean() > 18.5  # P(best missing from 60 draws) = 0.95**60 ~ 5 %


# --- crossover -------------------------------------------------------------------------------


def test_one_point_preserves_lengths_and_codons_per_position() -> None:
    parents = random_population(40, 13, 1000, rng(2))
    children = one_point(parents, 1.0, rng(9))
    assert children.shape == parents.shape
    for k in range(0, 40, 2):
        for col in range(13):
            assert sorted(children[k : k + 2, col]) == sorted(parents[k : k + 2, col])


def test_one_point_cut_is_uniform_in_1_to_len_minus_1() -> None:
    length, pairs = 5, 400
    parents = np.tile(np.array([[0] * length, [1] * length], dtype=np.int64), (pairs, 1))
    children = one_point(parents, 1.0, rng(11))
    cuts = []
    for child in children[0::2]:
        cut = int(np.argmax(child))  # 0 … 0 1 … 1: first 1 is the cut
        assert child.tolist() == [0] * cut + [1] * (length - cut)
        cuts.append(cut)
    assert set(cuts) == {1, 2, 3, 4}
    assert np.array_equal(children[1::2], 1 - children[0::2])


def test_one_point_probability_and_originals_untouched() -> None:
    parents = np.tile(np.array([[0] * 6, [1] * 6], dtype=np.int64), (500, 1))
    before = parents.copy()
    assert np.array_equal(one_point(parents, 0.0, rng(1)), parents)
    crossed = one_point(parents, 0.3, rng(1))
    rate = np.mean(np.any(crossed[0::2] != parents[0::2], axis=1))
    assert abs(rate - 0.3) < 0.07
    assert np.array_equal(parents, before)


def test_one_point_odd_row_and_short_genotypes_are_copied() -> None:
    parents = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2]], dtype=np.int64)
    children = one_point(parents, 1.0, rng(0))
    assert children[2].tolist() == [2, 2, 2]
    assert children[:2].tolist() != parents[:2].tolist()
    short = np.array([[4], [5]], dtype=np.int64)
    assert one_point(short, 1.0, rng(0)).tolist() == [[4], [5]]


def test_no_crossover_copies_and_draws_nothing() -> None:
    parents = random_population(4, 5, 10, rng(0))
    generator = rng(3)
    children = no_crossover(parents, 1.0, generator)
    assert np.array_equal(children, parents) and children is not parents
    assert generator.random() == rng(3).random()


# --- mutation --------------------------------------------------------------------------------


def test_mutation_rate_is_near_p_c() -> None:
    genotypes = random_population(200, 1000, 40_000, rng(4))
    mutated = uniform_mutation(genotypes, 1.0, 0.1, 40_000, rng(5))
    rate = float(np.mean(mutated != genotypes))
    expected = 0.1 * (1 - 1 / 40_000)
    sigma = (expected * (1 - expected) / genotypes.size) ** 0.5
    assert abs(rate - expected) < 5 * sigma
    assert mutated.min() >= 0 and mutated.max() < 40_000


def test_mutation_p_m_selects_whole_genotypes() -> None:
    genotypes = np.zeros((2000, 50), dtype=np.int64)
    mutated = uniform_mutation(genotypes, 0.25, 1.0, 1_000_000, rng(6))
    touched = np.any(mutated != genotypes, axis=1)
    assert abs(touched.mean() - 0.25) < 0.04
    assert np.all(np.count_nonzero(mutated[touched], axis=1) >= 45)  # all codons redrawn


@pytest.mark.parametrize(("p_m", "p_c"), [(0.0, 1.0), (1.0, 0.0)])
def test_mutation_off_leaves_genotypes_alone(p_m: float, p_c: float) -> None:
    genotypes = random_population(30, 40, 100, rng(7))
    before = genotypes.copy()
    assert np.array_equal(uniform_mutation(genotypes, p_m, p_c, 100, rng(8)), before)
    assert np.array_equal(genotypes, before)


def test_mutation_values_cover_the_codon_range() -> None:
    mutated = uniform_mutation(np.full((100, 100), 7, np.int64), 1.0, 1.0, 3, rng(9))
    assert set(np.unique(mutated).tolist()) == {0, 1, 2}


def test_mutation_does_not_modify_its_input() -> None:
    genotypes = random_population(10, 10, 50, rng(10))
    before = genotypes.copy()
    uniform_mutation(genotypes, 1.0, 1.0, 50, rng(11))
    assert np.array_equal(genotypes, before)


# --- elites and registry ---------------------------------------------------------------------


def test_elite_mask_takes_the_k_best_lower_index_first() -> None:
    fitness = np.array([1.0, 5.0, 5.0, 3.0, 5.0])
    assert elite_mask(fitness, 0).tolist() == [False] * 5
    assert elite_mask(fitness, 2).tolist() == [False, True, True, False, False]
    assert elite_mask(fitness, 4).tolist() == [False, True, True, True, True]


def test_resolve_finds_every_registered_operator() -> None:
    assert resolve("selection", "tournament") is tournament
    assert resolve("crossover", "one_point") is one_point
    assert resolve("crossover", "none") is no_crossover
    assert resolve("mutation", "uniform") is uniform_mutation
    for name, op in REPLACEMENT.items():
        assert resolve("replacement", name) is op
    assert set(SELECTION) == {"tournament"} and set(CROSSOVER) == {"one_point", "none"}
    assert set(MUTATION) == {"uniform"} and set(REPLACEMENT) == {"parents", "pairs", "generational"}


def test_resolve_unknown_name_lists_known_names() -> None:
    with pytest.raises(ConfigError) as err:
        resolve("crossover", "two_point")
    assert err.value.where == "ge.crossover"
    assert "'two_point'" in err.value.what and "none, one_point" in err.value.what


def test_resolve_unknown_kind() -> None:
    with pytest.raises(ConfigError, match="crossover, mutation, replacement, selection"):
        resolve("fitness", "x")  # type: ignore[call-overload]
