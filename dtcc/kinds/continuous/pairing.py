"""Algorithm 4's evaluation phase: random pairs of trees and action sets, and their means.

Every individual of both populations must be scored, so after the ``n_pairs`` random pairs,
each tree that drew no pair gets one with a random action set, and then each action set that
still has none gets one with a random tree (the thesis: "an extra pair is added by selecting
a random individual from the other population"). An individual's fitness is the mean score
of the pairs it took part in.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence

import numpy as np

__all__ = ["make_pairs", "pair_fitness"]

Pair = tuple[int, int]
"""(tree index, action-set index)."""


def make_pairs(n_trees: int, n_sets: int, n_pairs: int, rng: np.random.Generator) -> list[Pair]:
    """``n_pairs`` uniform random pairs, then one extra pair per individual left out.

    Draws come in a fixed order (all random pairs, then the trees' extras in index order,
    then the sets' extras), so the pairs depend only on the Generator's seed.
    """
    trees = rng.integers(n_trees, size=n_pairs).tolist()
    sets = rng.integers(n_sets, size=n_pairs).tolist()
    pairs: list[Pair] = list(zip(trees, sets, strict=True))
    seen_trees = set(trees)
    for tree in range(n_trees):
        if tree not in seen_trees:
            pairs.append((tree, int(rng.integers(n_sets))))
    seen_sets = {s for _, s in pairs}
    for action_set in range(n_sets):
        if action_set not in seen_sets:
            pairs.append((int(rng.integers(n_trees)), action_set))
    return pairs


def pair_fitness(pairs: Sequence[Pair], scores: Sequence[float], n_trees: int, n_sets: int,
                 invalid: float, valid_tree: Sequence[bool]) -> tuple[list[float], list[float]]:
    """Each tree's and each action set's mean score over its pairs (Algorithm 4, lines 5–16).

    A pair whose tree is invalid (the genotype mapped to no tree) scores ``invalid`` and says
    nothing about the action set, so it counts for the tree only; a set whose every pair had
    an invalid tree gets ``invalid`` too (deviation from the thesis, which averaged them in:
    one unlucky pairing would otherwise sink a good set far below every real score).
    """
    per_tree: list[list[float]] = [[] for _ in range(n_trees)]
    per_set: list[list[float]] = [[] for _ in range(n_sets)]
    for (tree, action_set), score in zip(pairs, scores, strict=True):
        per_tree[tree].append(score)
        if valid_tree[tree]:
            per_set[action_set].append(score)

    def mean(values: list[float]) -> float:
        return statistics.fmean(values) if values else invalid

    return [mean(v) for v in per_tree], [mean(v) for v in per_set]
