"""Algorithm 4's pairing: every individual paired at least once, means per individual."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from dtcc.kinds.continuous import make_pairs, pair_fitness


@given(st.integers(1, 40), st.integers(1, 40), st.integers(1, 60), st.integers(0, 2**32))
def test_every_individual_appears_and_the_random_pairs_come_first(
        n_trees: int, n_sets: int, n_pairs: int, seed: int) -> None:
    pairs = make_pairs(n_trees, n_sets, n_pairs, np.random.default_rng(seed))
    assert {t for t, _ in pairs} == set(range(n_trees))
    assert {s for _, s in pairs} == set(range(n_sets))
    extras = pairs[n_pairs:]
    first_trees = {t for t, _ in pairs[:n_pairs]}
    # one extra per left-out individual, no more
    assert len(extras) == (n_trees - len(first_trees)) + len(
        set(range(n_sets)) - {s for _, s in pairs[:n_pairs + n_trees - len(first_trees)]})
    assert pairs == make_pairs(n_trees, n_sets, n_pairs, np.random.default_rng(seed))


def test_fitness_is_the_mean_over_an_individuals_pairs() -> None:
    pairs = [(0, 0), (1, 0), (0, 1), (2, 1)]
    trees, sets = pair_fitness(pairs, [10.0, 20.0, 30.0, -1000.0], 3, 2, -1000.0,
                               [True, True, False])
    assert trees == [20.0, 20.0, -1000.0]
    # tree 2 is invalid: its pair says nothing about set 1
    assert sets == [15.0, 30.0]
    _, only_invalid = pair_fitness([(0, 0)], [-1000.0], 1, 1, -1000.0, [False])
    assert only_invalid == [-1000.0]
