"""Genotypes that exercise a mapper: random ones and offspring that share most tests."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from dtcc.grammar import Grammar


def random_and_mutated(grammar: Grammar, rng: np.random.Generator,
                       lengths: Sequence[int] = (1, 8, 64, 300), per_length: int = 15,
                       parents: int = 20) -> list[np.ndarray]:
    """Random genotypes of several lengths, sampled derivations and their point mutants.

    Offspring share most tests with their parents: that is what the test caches see.
    """
    out = [rng.integers(0, 2**30, n) for n in lengths for _ in range(per_length)]
    for _ in range(parents):
        parent = np.array(grammar.sample_genotype(rng, 16) + [0] * 4)
        out.append(parent)
        for _ in range(3):
            child = parent.copy()
            child[rng.integers(child.size)] = rng.integers(0, 2**30)
            out.append(child)
    return out
