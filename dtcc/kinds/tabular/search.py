"""The population of thesis Algorithm 6: breed, evaluate, replace; single- or multi-objective.

Single-objective: "best-wise" parent selection (the population by descending fitness, the
(2i)-th best mating the (2i+1)-th), one-point crossover, uniform mutation, and the thesis'
parent replacement (an offspring takes its parent's slot only when strictly better), all
reused from ``dtcc.ge``. Multi-objective: NSGA-II — crowded binary tournaments for mating,
and survival of the best ``n_p`` of parents plus offspring by rank and crowding.

:class:`TableSearch` is this search behind the run framework's Search seam (ask/tell, a
plain-JSON state). It holds no generator: the caller passes generation ``g``'s, drawn from
``SeedSequence(seed, spawn_key=(0, g))``, so a resumed run is identical to an uninterrupted
one. Scores are signed (higher is better) with shape ``(n_p, objectives)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import ConfigError
from dtcc.ge import as_population, one_point, random_population, replace_parents, uniform_mutation
from dtcc.kinds.tabular.config import SearchSettings
from dtcc.kinds.tabular.nsga2 import best_wise, crowded_tournament, survivors
from dtcc.run.seeds import generator

__all__ = ["STATE_FORMAT", "ScoredPopulation", "TableSearch", "TableSettings", "breed",
           "generation_rng", "initial", "merge"]

STATE_FORMAT = "dtcc.tabular.search/1"
Ints = NDArray[np.int64]
Floats = NDArray[np.float64]


def generation_rng(seed: int, generation: int) -> np.random.Generator:
    """The generator that breeds ``generation`` (0 draws the initial population)."""
    return generator(seed, "search", generation)


@dataclass(frozen=True)
class ScoredPopulation:
    """Genotypes, their signed scores, and how many offspring generations are merged."""

    genotypes: Ints
    scores: Floats
    generation: int

    def state(self) -> dict[str, Any]:
        """Plain JSON for the checkpoint (floats round-trip exactly)."""
        return {"format": STATE_FORMAT, "generation": self.generation,
                "genotypes": self.genotypes.tolist(), "scores": self.scores.tolist()}

    @staticmethod
    def from_state(state: Mapping[str, Any], settings: SearchSettings,
                   objectives: int) -> ScoredPopulation:
        """Rebuild from ``state``; every shape problem is a ``ConfigError``."""
        where = "checkpoint: search"
        if not isinstance(state, Mapping) or state.get("format") != STATE_FORMAT:
            raise ConfigError(where, f"not a {STATE_FORMAT} state")
        try:
            genotypes = as_population(state["genotypes"], settings.genotype_length,
                                      settings.codon_max, f"{where}.genotypes")
            scores = np.array(state["scores"], dtype=np.float64)
            generation = int(state["generation"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(where, f"corrupted ({exc})") from None
        if genotypes.shape[0] != settings.n_p or scores.shape != (settings.n_p, objectives):
            raise ConfigError(where, "population or scores do not match the configuration")
        return ScoredPopulation(genotypes, scores, generation)


def initial(settings: SearchSettings, rng: np.random.Generator) -> Ints:
    """The random initial population (generation 0)."""
    return random_population(settings.n_p, settings.genotype_length, settings.codon_max, rng)


def breed(population: ScoredPopulation, settings: SearchSettings, multi: bool,
          rng: np.random.Generator) -> tuple[Ints, Ints]:
    """Offspring of the next generation and the parent slot each came from.

    Draw order from the generation's generator: the mating tournament (NSGA-II only),
    then crossover, then mutation.
    """
    n = settings.n_p
    if multi:
        parents = crowded_tournament(population.scores, n, rng)
    else:
        parents = best_wise(population.scores[:, 0])
    crossed = one_point(population.genotypes[parents], settings.p_x, rng)
    offspring = uniform_mutation(crossed, settings.p_m, settings.p_c, settings.codon_max, rng)
    return offspring, parents


def merge(population: ScoredPopulation, parents: Ints, offspring: Ints, scores: Floats,
          multi: bool) -> ScoredPopulation:
    """Replacement: NSGA-II survival over parents + offspring, or the thesis' parent rule."""
    if multi:
        genotypes = np.vstack([population.genotypes, offspring])
        union = np.vstack([population.scores, scores])
        keep = survivors(union, population.genotypes.shape[0])
        return ScoredPopulation(genotypes[keep], union[keep], population.generation + 1)
    protected = np.zeros(population.genotypes.shape[0], dtype=np.bool_)
    kept, fitness = replace_parents(population.genotypes, population.scores[:, 0], parents,
                                    offspring, scores[:, 0], protected)
    return ScoredPopulation(kept, fitness[:, None].copy(), population.generation + 1)


@dataclass(frozen=True)
class TableSettings:
    """What a table search is built from: GE's settings, the objectives, NSGA-II or not."""

    search: SearchSettings
    objectives: int
    multi: bool


class TableSearch:
    """Ask/tell over the population: ask the next genotypes, tell their signed scores."""

    def __init__(self, settings: SearchSettings, multi: bool,
                 population: ScoredPopulation | None = None) -> None:
        self.settings, self.multi, self.population = settings, multi, population
        self._asked: tuple[Ints, Ints | None] | None = None

    @property
    def next_generation(self) -> int:
        """Which generation the next ask breeds (0: the initial population)."""
        return 0 if self.population is None else self.population.generation + 1

    def ask(self, rng: np.random.Generator) -> Ints:
        """Genotypes to score: the initial population, then each generation's offspring."""
        if self.population is None:
            self._asked = (initial(self.settings, rng), None)
        else:
            offspring, parents = breed(self.population, self.settings, self.multi, rng)
            self._asked = (offspring, parents)
        return self._asked[0]

    def tell(self, scores: Floats) -> None:
        """Merge the scored genotypes of the last ask into the population."""
        if self._asked is None:
            raise RuntimeError("tell() without an ask()")
        genotypes, parents = self._asked
        self._asked = None
        if self.population is None or parents is None:
            self.population = ScoredPopulation(genotypes, scores, 0)
        else:
            self.population = merge(self.population, parents, genotypes, scores, self.multi)

    def state(self) -> dict[str, Any]:
        """The population's state (nothing is pending between generations)."""
        if self.population is None:
            raise RuntimeError("no population yet")
        return self.population.state()

    @classmethod
    def from_state(cls, settings: TableSettings, state: Mapping[str, Any]) -> TableSearch:
        """The search a checkpoint's population continues (``ScoredPopulation.from_state``)."""
        population = ScoredPopulation.from_state(state, settings.search, settings.objectives)
        return cls(settings.search, settings.multi, population)
