"""Fixed-length integer genotypes, the only thing the GE layer knows about an individual.

A genotype is a one-dimensional ``numpy`` array of ``int64`` codons in ``[0, codon_max)``;
a population is a two-dimensional array, one genotype per row. Arrays rather than tuples
because every operator is a few whole-array numpy expressions (masks, ``where``), and a
population of 200 x 1024 codons is then one contiguous block instead of 200 000 Python ints.
The grammar layer reads a genotype with ``codon % n_productions`` (thesis Algorithm 2), so
nothing here depends on any grammar: ``codon_max`` only has to be much greater than the
largest production list for that modulo to be close to uniform.

Fixed length (thesis chapter 7.2): the genotype length bounds the size of the tree, which is
what keeps the evolved policies small enough to read.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TypeAlias

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import ConfigError

__all__ = ["Genotype", "Population", "as_population", "random_population"]

Genotype: TypeAlias = NDArray[np.int64]
"""One individual: shape ``(genotype_length,)``, codons in ``[0, codon_max)``."""

Population: TypeAlias = NDArray[np.int64]
"""Many individuals: shape ``(n, genotype_length)``, one genotype per row."""


def random_population(
    n: int, length: int, codon_max: int, rng: np.random.Generator
) -> Population:
    """Draw ``n`` genotypes with every codon uniform in ``[0, codon_max)``.

    One ``rng.integers`` call fills the whole block row by row, so the result depends only on
    the generator's state, never on how the caller later splits the work.

    Args:
        n: Number of genotypes (rows).
        length: Codons per genotype (the thesis' ``s_i``).
        codon_max: Exclusive upper bound of a codon.
        rng: The generator to draw from; it is advanced.

    Returns:
        A new ``(n, length)`` ``int64`` array.
    """
    return rng.integers(0, codon_max, size=(n, length), dtype=np.int64)


def as_population(
    rows: Sequence[Sequence[int]] | Population, length: int, codon_max: int, where: str
) -> Population:
    """Check and convert genotypes that come from outside (a checkpoint, a config file).

    Args:
        rows: Genotypes as nested lists of ints (JSON) or an integer array.
        length: The codon count every row must have.
        codon_max: Exclusive upper bound every codon must respect.
        where: Names the source in the error message, e.g. ``"checkpoint: population"``.

    Returns:
        A new ``(len(rows), length)`` ``int64`` array.

    Raises:
        ConfigError: A row of the wrong length, a codon that is not an int, or out of range.
    """
    if isinstance(rows, np.ndarray):
        if rows.ndim != 2 or rows.shape[1] != length or rows.dtype.kind not in "iu":
            raise ConfigError(where, f"expected an integer array of shape (n, {length})")
    else:
        for i, row in enumerate(rows):
            if len(row) != length:
                raise ConfigError(where, f"genotype {i} has {len(row)} codons, expected {length}")
            if not all(isinstance(c, int | np.integer) and not isinstance(c, bool) for c in row):
                raise ConfigError(where, f"genotype {i} holds a codon that is not an integer")
    array = np.array(rows, dtype=np.int64).reshape(len(rows), length)
    bad = np.argwhere((array < 0) | (array >= codon_max))
    if bad.size:
        i, j = (int(v) for v in bad[0])
        raise ConfigError(
            where, f"genotype {i} codon {j} is {int(array[i, j])}, outside [0, {codon_max})"
        )
    return array
