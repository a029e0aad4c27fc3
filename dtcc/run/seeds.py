"""Every named random stream of every run kind: one table of spawn keys, one way to draw.

A run descends all its randomness from ``numpy.random.SeedSequence(seed)``; the first
number of a stream's spawn key says what the stream is for, the rest index it (generation,
evaluation, population). The kinds used to keep these numbers in their own constants and
seven copies of a ``_rng`` helper, so the same number meant "training episodes" in one kind
and "tree GP variation" in another with nothing to say so. The numbers cannot change (every
saved run and published result depends on them), so this table names each one, says which
kinds draw from it, and is the only place a kind takes a stream from. Numbers repeat across
kinds (a run is of one kind, so their streams never meet), never within a kind: that is
checked by ``tests/run/test_seeds.py``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np

__all__ = ["PURPOSES", "Purpose", "generator", "key", "sequence"]


@dataclass(frozen=True)
class Purpose:
    """One named stream: its spawn key's first number and the kinds that draw from it."""

    number: int
    kinds: tuple[str, ...]
    doc: str


_EPISODIC = ("discrete", "continuous", "team")

PURPOSES: Final[dict[str, Purpose]] = {
    "search": Purpose(0, ("discrete", "continuous", "tabular", "team"),
                      "(0, g) GE's ask in generation g; teams (0, k, g) for population k"),
    "evaluation": Purpose(1, _EPISODIC, "(1, g, i) the training episodes of evaluation i "
                                        "of generation g (an individual, a pair, a team)"),
    "test": Purpose(2, _EPISODIC, "(2,) the final test episodes (also dtcc test, simplify's "
                                  "visits and the review tools' episodes)"),
    "shared_evaluation": Purpose(5, ("discrete", "continuous"),
                                 "(5,) the training episodes (episode_seeds = fixed) and "
                                 "Q-learning stream (exploration_seeds = fixed) every "
                                 "evaluation of the run shares"),
    "umda": Purpose(3, ("continuous",), "(3, g) UMDA_c's sampling of action sets"),
    "coevo_pairing": Purpose(4, ("continuous",), "(4, g) Algorithm 4's random pairing"),
    "folds": Purpose(3, ("tabular",), "(3,) the table's folds"),
    "adoption": Purpose(4, ("team",), "(4, g) which population's best is adopted, and where"),
    "cma": Purpose(0, ("vision",), "(0, g) CMA-ES sampling of kernel sets"),
    "gp": Purpose(1, ("vision",), "(1, g) tree GP's variation"),
    "vision_pairing": Purpose(2, ("vision",), "(2, g) the pairing of kernel sets and trees"),
    "vision_episodes": Purpose(3, ("vision",), "(3, g) the generation's episode seeds "
                                               "(common to all its pairs)"),
    "behaviour_episode": Purpose(4, ("vision",), "(4,) the recorded behaviour episode"),
    "behaviour_samples": Purpose(5, ("vision",), "(5,) the trees' behaviour samples"),
    "vision_test": Purpose(6, ("vision",), "(6,) the final test episodes of a pipeline"),
}


def key(purpose: str, *index: int) -> tuple[int, ...]:
    """The spawn key of ``purpose``'s stream at ``index`` (e.g. generation, evaluation)."""
    return (PURPOSES[purpose].number, *index)


def sequence(seed: int, purpose: str, *index: int) -> np.random.SeedSequence:
    """The ``SeedSequence`` of ``purpose``'s stream at ``index`` under the run's seed."""
    return np.random.SeedSequence(seed, spawn_key=key(purpose, *index))


def generator(seed: int, purpose: str, *index: int) -> np.random.Generator:
    """A ``Generator`` on ``purpose``'s stream at ``index`` under the run's seed."""
    return np.random.default_rng(sequence(seed, purpose, *index))
