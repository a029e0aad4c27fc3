"""NSGA-II ranks, crowding and survival on hand-worked cases (all objectives maximised)."""

from __future__ import annotations

import math

import numpy as np

from dtcc.kinds.tabular.nsga2 import (
    best_wise,
    crowded_tournament,
    crowding_distance,
    dominates,
    non_dominated_sort,
    survivors,
)

# Accuracy (max) and -M (max); three fronts by hand:
#   front 0: (0.9, -50), (0.8, -20), (0.6, -10)
#   front 1: (0.85, -60) [by (0.9,-50)], (0.7, -25) [by (0.8,-20)]
#   front 2: (0.6, -70) [by (0.85,-60) and others]
POINTS = np.array([[0.9, -50], [0.85, -60], [0.8, -20], [0.7, -25], [0.6, -10], [0.6, -70]])


def test_dominates() -> None:
    assert dominates(np.array([1.0, 2.0]), np.array([1.0, 1.0]))
    assert not dominates(np.array([1.0, 1.0]), np.array([1.0, 1.0]))
    assert not dominates(np.array([2.0, 0.0]), np.array([1.0, 1.0]))


def test_ranks_by_hand() -> None:
    assert non_dominated_sort(POINTS).tolist() == [0, 1, 0, 1, 0, 2]


def test_equal_points_share_a_rank() -> None:
    assert non_dominated_sort(np.array([[1.0, 1.0], [1.0, 1.0], [0.0, 0.0]])).tolist() == [0, 0, 1]


def test_crowding_by_hand() -> None:
    front = np.array([[0.0, 4.0], [1.0, 3.0], [3.0, 1.0], [4.0, 0.0]])
    distance = crowding_distance(front)
    assert math.isinf(distance[0]) and math.isinf(distance[3])
    # Row 1: neighbours span 3 of 4 in each objective; row 2 likewise.
    assert distance[1:3].tolist() == [3 / 4 + 3 / 4, 3 / 4 + 3 / 4]
    front = np.array([[0.0, 4.0], [0.5, 3.5], [3.0, 1.0], [4.0, 0.0]])
    distance = crowding_distance(front)
    assert distance[1] == (3.0 / 4 + 3.0 / 4) and distance[2] == (3.5 / 4 + 3.5 / 4)


def test_crowding_ignores_objectives_without_range() -> None:
    distance = crowding_distance(np.array([[1.0, 0.0], [1.0, 1.0], [1.0, 3.0]]))
    assert distance[1] == 1.0


def test_survivors_keep_whole_fronts_then_the_least_crowded() -> None:
    assert sorted(survivors(POINTS, 3).tolist()) == [0, 2, 4]
    chosen = survivors(POINTS, 4).tolist()
    assert sorted(chosen[:3]) == [0, 2, 4] and chosen[3] in (1, 3)


def test_survivors_put_repeated_scores_last() -> None:
    scores = np.array([[1.0, 0.0]] * 4 + [[0.5, 0.5], [0.0, 0.9]])
    chosen = survivors(scores, 3).tolist()
    assert chosen.count(0) + chosen.count(1) + chosen.count(2) + chosen.count(3) == 1
    assert {4, 5} <= set(chosen)


def test_crowded_tournament_prefers_lower_rank() -> None:
    scores = np.array([[1.0, 1.0], [0.0, 0.0]])
    winners = crowded_tournament(scores, 200, np.random.default_rng(0))
    pairs = np.random.default_rng(0).integers(0, 2, size=(200, 2))
    # Row 1 wins exactly the tournaments where both entrants are row 1.
    assert winners.tolist() == np.where(pairs.sum(axis=1) == 2, 1, 0).tolist()


def test_best_wise_orders_by_descending_fitness_with_stable_ties() -> None:
    assert best_wise(np.array([0.2, 0.9, 0.5, 0.9])).tolist() == [1, 3, 2, 0]
