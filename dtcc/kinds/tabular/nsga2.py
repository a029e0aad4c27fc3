"""NSGA-II (Deb et al. 2002) and the thesis' "best-wise" selection, all objectives maximised.

A small implementation rather than DEAP or pymoo: both would need their own individual
and fitness containers around our genotype arrays, and the pieces are short. Every function
is deterministic given its inputs (ties go to the lower index), so a run depends on its
seed alone; only the mating tournament draws from a generator.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["best_wise", "crowded_tournament", "crowding_distance", "dominates",
           "non_dominated_sort", "survivors"]

Floats = NDArray[np.float64]
Ints = NDArray[np.int64]


def dominates(a: Floats, b: Floats) -> bool:
    """``a`` is at least as good as ``b`` everywhere and better somewhere (maximising)."""
    return bool(np.all(a >= b) and np.any(a > b))


def non_dominated_sort(scores: Floats) -> Ints:
    """The Pareto rank of every row of ``scores`` (0 = not dominated by any row).

    The dominance matrix is built with numpy (``O(M·N²)`` memory, fine for the thesis'
    population of 1000 and its union with the offspring), then fronts are peeled off.
    """
    n = scores.shape[0]
    ge = np.all(scores[:, None, :] >= scores[None, :, :], axis=2)
    gt = np.any(scores[:, None, :] > scores[None, :, :], axis=2)
    dom = ge & gt  # dom[i, j]: i dominates j
    count = dom.sum(axis=0)
    rank = np.full(n, -1, dtype=np.int64)
    level = 0
    current = np.flatnonzero(count == 0)
    while current.size:
        rank[current] = level
        count = count - dom[current].sum(axis=0)
        count[rank >= 0] = -1
        current = np.flatnonzero(count == 0)
        level += 1
    return rank


def crowding_distance(scores: Floats) -> Floats:
    """Crowding distance of each row within one front (boundary rows get +inf).

    Per objective, rows are sorted (stable) and each interior row adds the gap between its
    neighbours divided by the objective's range; an objective with no range adds nothing.
    """
    n, m = scores.shape
    distance = np.zeros(n, dtype=np.float64)
    if n <= 2:
        distance[:] = np.inf
        return distance
    for j in range(m):
        order = np.argsort(scores[:, j], kind="stable")
        column = scores[order, j]
        span = column[-1] - column[0]
        distance[order[0]] = distance[order[-1]] = np.inf
        if span > 0:
            distance[order[1:-1]] += (column[2:] - column[:-2]) / span
    return distance


def _crowding_all(scores: Floats, rank: Ints) -> Floats:
    distance = np.zeros(scores.shape[0], dtype=np.float64)
    for level in np.unique(rank):
        members = np.flatnonzero(rank == level)
        distance[members] = crowding_distance(scores[members])
    return distance


def survivors(scores: Floats, n: int) -> Ints:
    """NSGA-II environmental selection: the ``n`` best rows by rank, then by crowding.

    Whole fronts are kept while they fit; the front that does not fit gives its least
    crowded rows (largest distance, ties to the lower index). Rows whose scores repeat an
    earlier row's are ranked after every distinct row: without that, copies of one cheap
    tree fill the first front and the population loses its diversity (a known failure of
    plain NSGA-II on discrete objectives such as M).

    Returns:
        The chosen row indices, best first.
    """
    _, first = np.unique(scores, axis=0, return_index=True)
    distinct = np.zeros(scores.shape[0], dtype=np.bool_)
    distinct[first] = True
    order = np.concatenate([_ordered(scores, np.flatnonzero(distinct)),
                            _ordered(scores, np.flatnonzero(~distinct))])
    chosen: Ints = order[:n].astype(np.int64)
    return chosen


def _ordered(scores: Floats, rows: Ints) -> Ints:
    """``rows`` sorted by (rank, -crowding, index) among themselves."""
    if rows.size == 0:
        return rows
    sub = scores[rows]
    rank = non_dominated_sort(sub)
    crowd = _crowding_all(sub, rank)
    ordered: Ints = rows[np.lexsort((rows, -crowd, rank))]
    return ordered


def crowded_tournament(scores: Floats, n: int, rng: np.random.Generator) -> Ints:
    """``n`` parents by binary tournaments: lower rank wins, then larger crowding distance.

    Entrants are drawn with replacement in one ``rng.integers(0, N, (n, 2))`` call; a full
    tie goes to the first entrant.
    """
    rank = non_dominated_sort(scores)
    crowd = _crowding_all(scores, rank)
    pairs = rng.integers(0, scores.shape[0], size=(n, 2), dtype=np.int64)
    a, b = pairs[:, 0], pairs[:, 1]
    second = (rank[b] < rank[a]) | ((rank[b] == rank[a]) & (crowd[b] > crowd[a]))
    winners: Ints = np.where(second, b, a)
    return winners


def best_wise(fitness: Floats) -> Ints:
    """The thesis' single-objective selection: the population by descending fitness.

    Crossover pairs consecutive rows, so the (2i)-th best mates with the (2i+1)-th best
    (chapter 7.2); ties keep the lower index first.
    """
    order: Ints = np.argsort(-fitness, kind="stable").astype(np.int64)
    return order
