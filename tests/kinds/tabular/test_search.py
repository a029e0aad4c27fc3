"""The population step of Algorithm 6: best-wise + parent replacement, or NSGA-II survival."""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.errors import ConfigError
from dtcc.kinds.tabular.config import SearchSettings
from dtcc.kinds.tabular.nsga2 import non_dominated_sort
from dtcc.kinds.tabular.search import ScoredPopulation, breed, generation_rng, initial, merge

SETTINGS = SearchSettings(n_p=8, genotype_length=6, codon_max=50)


def population(objectives: int, seed: int = 0) -> ScoredPopulation:
    genotypes = initial(SETTINGS, generation_rng(seed, 0))
    scores = np.random.default_rng(seed).random((SETTINGS.n_p, objectives))
    return ScoredPopulation(genotypes, scores, 0)


def test_single_objective_pairs_the_best_and_never_loses_fitness() -> None:
    pop = population(1)
    offspring, parents = breed(pop, SETTINGS, False, generation_rng(3, pop.generation + 1))
    assert parents.tolist() == np.argsort(-pop.scores[:, 0], kind="stable").tolist()
    told = np.random.default_rng(9).random((SETTINGS.n_p, 1))
    after = merge(pop, parents, offspring, told, False)
    assert after.generation == 1
    assert (after.scores[:, 0] >= pop.scores[:, 0]).all()  # a slot only ever improves


def test_nsga2_survival_keeps_the_union_front() -> None:
    pop = population(2)
    offspring, parents = breed(pop, SETTINGS, True, generation_rng(3, pop.generation + 1))
    told = np.random.default_rng(9).random((SETTINGS.n_p, 2))
    after = merge(pop, parents, offspring, told, True)
    union = np.vstack([pop.scores, told])
    front = {tuple(r) for r in union[non_dominated_sort(union) == 0].tolist()}
    kept = {tuple(r) for r in after.scores.tolist()}
    assert after.genotypes.shape == pop.genotypes.shape
    assert front <= kept or len(front) > SETTINGS.n_p


def test_breeding_depends_on_seed_and_generation_only() -> None:
    pop = population(2)
    a, _ = breed(pop, SETTINGS, True, generation_rng(1, pop.generation + 1))
    b, _ = breed(pop, SETTINGS, True, generation_rng(1, pop.generation + 1))
    later = ScoredPopulation(pop.genotypes, pop.scores, 5)
    c, _ = breed(later, SETTINGS, True, generation_rng(1, 6))
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_state_round_trip_and_shape_check() -> None:
    pop = population(2)
    back = ScoredPopulation.from_state(pop.state(), SETTINGS, 2)
    assert np.array_equal(back.genotypes, pop.genotypes) and np.array_equal(back.scores,
                                                                            pop.scores)
    with pytest.raises(ConfigError, match="do not match"):
        ScoredPopulation.from_state(pop.state(), SETTINGS, 3)
    with pytest.raises(ConfigError, match="not a"):
        ScoredPopulation.from_state({"format": "x"}, SETTINGS, 2)
