"""The genetic operators of thesis chapter 3.2, each a pure function over numpy arrays.

Selection returns population *indices*, not genotypes, because the thesis replacement needs
to know which population slot each offspring came from. Crossover and mutation return new
arrays and never modify their input. Every stochastic operator takes an explicit
``numpy.random.Generator`` and draws from it in a fixed, documented order, so a run is a
function of its seed alone (DESIGN.md, Conventions: determinism). Replacement is
deterministic and takes no generator: it runs in ``GrammaticalEvolution.tell``, which has none.

Operators are looked up by name (the names a TOML config uses) with :func:`resolve`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Literal, Protocol, TypeAlias, overload

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import ConfigError
from dtcc.ge.genotype import Population

__all__ = [
    "CROSSOVER",
    "MUTATION",
    "REPLACEMENT",
    "SELECTION",
    "CrossoverOp",
    "Indices",
    "MutationOp",
    "ReplacementOp",
    "SelectionOp",
    "elite_mask",
    "no_crossover",
    "one_point",
    "replace_generation",
    "replace_pairs",
    "replace_parents",
    "resolve",
    "tournament",
    "uniform_mutation",
]

Fitness: TypeAlias = NDArray[np.float64]
Indices: TypeAlias = NDArray[np.int64]
Mask: TypeAlias = NDArray[np.bool_]


class SelectionOp(Protocol):
    """Choose ``n`` parents (as population indices) from their fitness values."""

    def __call__(
        self, fitness: Fitness, n: int, size: int, rng: np.random.Generator
    ) -> Indices:
        """Return ``n`` population indices drawn with tournament ``size``, advancing ``rng``."""
        ...


class CrossoverOp(Protocol):
    """Recombine consecutive rows ``(0, 1), (2, 3), …`` into the same number of offspring."""

    def __call__(self, parents: Population, p_x: float, rng: np.random.Generator) -> Population:
        """Return new offspring; each pair is recombined with probability ``p_x``."""
        ...


class MutationOp(Protocol):
    """Perturb offspring codons, keeping them in ``[0, codon_max)``."""

    def __call__(
        self,
        genotypes: Population,
        p_m: float,
        p_c: float,
        codon_max: int,
        rng: np.random.Generator,
    ) -> Population:
        """Return mutated copies: rows with probability ``p_m``, codons with ``p_c``."""
        ...


class ReplacementOp(Protocol):
    """Merge evaluated offspring into the population; slots in ``protected`` never change."""

    def __call__(
        self,
        population: Population,
        fitness: Fitness,
        parents: Indices,
        offspring: Population,
        offspring_fitness: Fitness,
        protected: Mask,
    ) -> tuple[Population, Fitness]:
        """Return the new ``(population, fitness)``; the inputs are not modified."""
        ...


def tournament(fitness: Fitness, n: int, size: int, rng: np.random.Generator) -> Indices:
    """Run ``n`` tournaments of ``size`` entrants; each winner is the fittest entrant.

    Entrants are drawn uniformly *with* replacement (as DEAP's ``selTournament``, which the
    thesis code used), all in one ``rng.integers(0, len(fitness), size=(n, size))`` call.
    A tie goes to the entrant drawn first, so equal fitness never depends on array order
    tricks or on the platform's ``argmax``.

    Args:
        fitness: Fitness of every population member; higher is better.
        n: Number of tournaments, i.e. of parents returned (the thesis runs ``n_p``).
        size: Entrants per tournament (``s_t``); 1 is uniform random selection.
        rng: Generator for the entrants' draw.

    Returns:
        The ``n`` winners' population indices, in tournament order.
    """
    entrants = rng.integers(0, len(fitness), size=(n, size), dtype=np.int64)
    winner = np.argmax(fitness[entrants], axis=1)  # first maximum = first drawn
    winners: Indices = entrants[np.arange(n), winner]
    return winners


def one_point(parents: Population, p_x: float, rng: np.random.Generator) -> Population:
    """Single-point crossover of each consecutive pair of rows, with probability ``p_x``.

    For pair ``k`` (rows ``2k`` and ``2k+1``) a cut ``c`` uniform in ``1 … length-1`` is
    drawn; when crossed, the children are ``a[:c] + b[c:]`` and ``b[:c] + a[c:]``, so lengths
    and the multiset of codons at every position are preserved. Draw order: one
    ``rng.random(pairs)`` for the decisions, then one ``rng.integers`` for all cuts (drawn
    even for pairs that do not cross, so the stream does not depend on the decisions). An odd
    last row has no mate and is copied. Genotypes shorter than 2 have no cut and are copied.

    Args:
        parents: Selected genotypes, paired by consecutive rows.
        p_x: Probability that a pair is crossed.
        rng: Generator for the decisions and cut points.

    Returns:
        New offspring array of the same shape as ``parents``.
    """
    children = parents.copy()
    pairs, length = len(parents) // 2, parents.shape[1]
    if pairs == 0 or length < 2:
        return children
    crossed = rng.random(pairs) < p_x
    cuts = rng.integers(1, length, size=pairs, dtype=np.int64)
    tail = (np.arange(length)[None, :] >= cuts[:, None]) & crossed[:, None]
    first, second = parents[0 : 2 * pairs : 2], parents[1 : 2 * pairs : 2]
    children[0 : 2 * pairs : 2] = np.where(tail, second, first)
    children[1 : 2 * pairs : 2] = np.where(tail, first, second)
    return children


def no_crossover(parents: Population, p_x: float, rng: np.random.Generator) -> Population:
    """Copy the parents unchanged (the thesis' ``p_x = 0`` setups); draws nothing.

    Args:
        parents: Selected genotypes.
        p_x: Ignored; accepted so every crossover shares one signature.
        rng: Ignored, and not advanced.

    Returns:
        A copy of ``parents``.
    """
    return parents.copy()


def uniform_mutation(
    genotypes: Population, p_m: float, p_c: float, codon_max: int, rng: np.random.Generator
) -> Population:
    """Mutate each genotype with probability ``p_m``: each codon, with ``p_c``, is redrawn.

    A redrawn codon is uniform in ``[0, codon_max)`` and may equal its old value (as in the
    thesis code's ``mutUniformInt``), so the observed change rate is ``p_c·(1 − 1/codon_max)``.
    Draw order: ``rng.random(n)`` for the genotypes, ``rng.random((n, length))`` for the
    codons, then one ``rng.integers`` for the new values of the chosen codons in row-major
    order.

    Args:
        genotypes: Offspring to mutate (not modified).
        p_m: Probability that a genotype is mutated at all (the thesis uses 1).
        p_c: Per-codon probability within a mutated genotype.
        codon_max: Exclusive upper bound of a new codon.
        rng: Generator for all three draws.

    Returns:
        A new array of the same shape.
    """
    n, length = int(genotypes.shape[0]), int(genotypes.shape[1])
    chosen = (rng.random(n) < p_m)[:, None] & (rng.random((n, length)) < p_c)
    mutated = genotypes.copy()
    mutated[chosen] = rng.integers(0, codon_max, size=int(chosen.sum()), dtype=np.int64)
    return mutated


def elite_mask(fitness: Fitness, k: int) -> Mask:
    """Mark the ``k`` fittest slots; among equal fitness the lower index is the elite.

    Args:
        fitness: Fitness of every population member.
        k: Number of elites (``0`` marks nothing).

    Returns:
        A boolean mask with exactly ``min(k, len(fitness))`` true entries.
    """
    mask = np.zeros(len(fitness), dtype=np.bool_)
    mask[np.argsort(-fitness, kind="stable")[:k]] = True
    return mask


def replace_parents(
    population: Population,
    fitness: Fitness,
    parents: Indices,
    offspring: Population,
    offspring_fitness: Fitness,
    protected: Mask,
) -> tuple[Population, Fitness]:
    """The thesis replacement: an offspring takes *its own* parent's slot if strictly better.

    Chapter 3.2: "a parent is replaced if and only if at least one of its offspring performs
    better than it". Offspring ``i`` was bred from the parent in slot ``parents[i]`` (with
    ``p_x = 0`` it is that parent's mutated copy; after one-point crossover it carries that
    parent's head), so it challenges that slot and no other; the thesis code, too, only ever
    compared an offspring with its first recorded parent (``np.argmin`` of a ``map`` object
    is always 0). Offspring are settled in order ``i = 0, 1, …``, each against the slot's
    *current* occupant, so a parent selected several times ends up holding the best of its
    offspring that beat it. Equal fitness never replaces; a protected (elite) slot is never
    challenged. Hence no slot's fitness ever decreases, nor the population's best.

    Args:
        population: Current genotypes (not modified).
        fitness: Their fitness (not modified).
        parents: Slot of each offspring's own parent.
        offspring: Evaluated offspring, row ``i`` bred from slot ``parents[i]``.
        offspring_fitness: Their fitness.
        protected: Slots that must not change (elites).

    Returns:
        New ``(population, fitness)`` arrays.
    """
    new_population, new_fitness = population.copy(), fitness.copy()
    for child, slot in enumerate(parents.tolist()):
        if not protected[slot] and offspring_fitness[child] > new_fitness[slot]:
            new_population[slot] = offspring[child]
            new_fitness[slot] = offspring_fitness[child]
    return new_population, new_fitness


def replace_pairs(
    population: Population,
    fitness: Fitness,
    parents: Indices,
    offspring: Population,
    offspring_fitness: Fitness,
    protected: Mask,
) -> tuple[Population, Fitness]:
    """The pairwise variant: a crossover pair's best offspring challenges its worst parent.

    Offspring ``2k`` and ``2k+1`` were bred from the parents in slots ``parents[2k]`` and
    ``parents[2k+1]``; pairs are settled in order ``k = 0, 1, …``, each against the slots'
    *current* occupants (an earlier pair may already have improved a slot). Within a pair the
    best offspring challenges the worst parent and, if it is better, takes its slot; then the
    other offspring challenges the other parent. Ties: the earlier offspring counts as the
    better one, the earlier parent as the worse one; equal fitness never replaces. A slot
    selected twice in a pair is one slot (only the best offspring challenges it); a protected
    (elite) slot is not challenged, so the pair's best offspring goes for the other parent.
    Hence no slot's fitness ever decreases, nor the population's best.

    Unlike the thesis (:func:`replace_parents`), where every offspring challenges its own
    parent only, the pair's worst parent is really found, so with ``p_x = 0`` offspring
    ``2k`` can take slot ``parents[2k+1]``; it is the config's ``replacement = "pairs"``.

    Args:
        population: Current genotypes (not modified).
        fitness: Their fitness (not modified).
        parents: Slot of each offspring's parent, two per pair (an odd last one alone).
        offspring: Evaluated offspring, row ``i`` bred from slot ``parents[i]`` and its mate.
        offspring_fitness: Their fitness.
        protected: Slots that must not change (elites).

    Returns:
        New ``(population, fitness)`` arrays.
    """
    new_population, new_fitness = population.copy(), fitness.copy()
    for start in range(0, len(parents), 2):
        pair = slice(start, start + 2)
        slots = [s for s in dict.fromkeys(parents[pair].tolist()) if not protected[s]]
        slots.sort(key=lambda s: new_fitness[s])  # worst first; stable keeps pair order
        challengers = start + np.argsort(-offspring_fitness[pair], kind="stable")
        for child, slot in zip(challengers.tolist(), slots, strict=False):
            if offspring_fitness[child] > new_fitness[slot]:
                new_population[slot] = offspring[child]
                new_fitness[slot] = offspring_fitness[child]
    return new_population, new_fitness


def replace_generation(
    population: Population,
    fitness: Fitness,
    parents: Indices,
    offspring: Population,
    offspring_fitness: Fitness,
    protected: Mask,
) -> tuple[Population, Fitness]:
    """Generational replacement: offspring ``i`` takes slot ``i`` unless that slot is elite.

    With ``elitism = 0`` the best can be lost; this is the textbook baseline the thesis'
    parent replacement is compared against, not the thesis method.

    Args:
        population: Current genotypes (not modified).
        fitness: Their fitness (not modified).
        parents: Unused (the offspring's slots are their own indices).
        offspring: One evaluated offspring per population slot.
        offspring_fitness: Their fitness.
        protected: Slots that keep their current occupant (elites).

    Returns:
        New ``(population, fitness)`` arrays.

    Raises:
        ValueError: The number of offspring differs from the population size.
    """
    if offspring.shape != population.shape:
        raise ValueError(
            f"generational replacement needs {len(population)} offspring, got {len(offspring)}"
        )
    return (
        np.where(protected[:, None], population, offspring),
        np.where(protected, fitness, offspring_fitness),
    )


SELECTION: Mapping[str, SelectionOp] = {"tournament": tournament}
"""Parent selection operators by config name."""

CROSSOVER: Mapping[str, CrossoverOp] = {"one_point": one_point, "none": no_crossover}
"""Crossover operators by config name."""

MUTATION: Mapping[str, MutationOp] = {"uniform": uniform_mutation}
"""Mutation operators by config name."""

REPLACEMENT: Mapping[str, ReplacementOp] = {
    "parents": replace_parents,
    "pairs": replace_pairs,
    "generational": replace_generation,
}
"""Replacement operators by config name; ``parents`` is the thesis'."""

Kind: TypeAlias = Literal["selection", "crossover", "mutation", "replacement"]
_REGISTRIES: Mapping[str, Mapping[str, object]] = {
    "selection": SELECTION,
    "crossover": CROSSOVER,
    "mutation": MUTATION,
    "replacement": REPLACEMENT,
}


@overload
def resolve(kind: Literal["selection"], name: str) -> SelectionOp: ...
@overload
def resolve(kind: Literal["crossover"], name: str) -> CrossoverOp: ...
@overload
def resolve(kind: Literal["mutation"], name: str) -> MutationOp: ...
@overload
def resolve(kind: Literal["replacement"], name: str) -> ReplacementOp: ...
def resolve(kind: Kind, name: str) -> object:
    """Look an operator up by the name a config file uses.

    Args:
        kind: ``"selection"``, ``"crossover"``, ``"mutation"`` or ``"replacement"``.
        name: The operator's registry name, e.g. ``"one_point"``.

    Returns:
        The operator function.

    Raises:
        ConfigError: Unknown kind or name; the message lists the known names.
    """
    registry = _REGISTRIES.get(kind)
    if registry is None:
        known = ", ".join(sorted(_REGISTRIES))
        raise ConfigError("ge", f"unknown operator kind {kind!r} (known: {known})")
    if name not in registry:
        known = ", ".join(sorted(registry))
        raise ConfigError(f"ge.{kind}", f"unknown {kind} operator {name!r} (known: {known})")
    return registry[name]
