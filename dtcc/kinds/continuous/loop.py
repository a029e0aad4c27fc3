"""The co-evolution loop (thesis chapter 4, Algorithm 4): trees and action sets, paired.

Each generation GE asks for its trees and UMDA_c^G for its action sets; Algorithm 4 pairs
them at random (every individual at least once); each pair is one fitness evaluation — the
tree's leaves Q-learn which of the set's slots to take while the environment receives the
slot's row — run through the same executor seam as discrete runs; each individual's fitness
is the mean over its pairs and both optimisers are told. The best pair ever seen is kept.

Randomness, under the run's ``SeedSequence(seed)``: ``(0, g)`` GE in generation ``g`` (as in
discrete runs), ``(1, g, p)`` the training of pair ``p``, ``(2,)`` the final test, ``(3, g)``
UMDA's sampling, ``(4, g)`` the pairing. The checkpoint after each generation holds both
optimisers' states, so resumed runs end identical to uninterrupted ones, with any workers.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from typing import Any

from dtcc.config import RunConfig
from dtcc.ge import GrammaticalEvolution
from dtcc.grammar import Grammar
from dtcc.kinds.continuous.pairing import Pair, make_pairs, pair_fitness
from dtcc.kinds.continuous.umda import UMDA, UMDASettings
from dtcc.kinds.episodic import (
    Best,
    Evaluation,
    Job,
    Mapped,
    Mapper,
    better,
    evaluation_seed,
    log_row,
    read_best,
    run_episodic,
    summary,
)
from dtcc.kinds.workspace import task_for
from dtcc.rl import INVALID_FITNESS, ActionTable
from dtcc.rl.coevo_params import CoevoParams
from dtcc.run import Reporter, RunDir, RunOutcome, Saved, map_jobs
from dtcc.run.seeds import generator

__all__ = ["KIND", "coevolve", "with_coevo"]

KIND = "coevolution"


def with_coevo(config: RunConfig) -> RunConfig:
    """The configuration with the ``[coevo]`` defaults filled in (what the run records)."""
    return config if config.coevo is not None else replace(config, coevo=CoevoParams())


def _expected_pairs(n_trees: int, n_sets: int, n_pairs: int) -> int:
    """Pairs per generation on average (random pairs plus expected extras), for progress."""
    missing_trees = n_trees * (1 - 1 / n_trees) ** n_pairs
    missing_sets = n_sets * (1 - 1 / n_sets) ** (n_pairs + missing_trees)
    return int(round(n_pairs + missing_trees + missing_sets))


def _update_best(best: Best | None, pairs: list[Pair], results: list[Evaluation],
                 mapped: list[Mapped | None], genotypes: list[Any],
                 sets: list[ActionTable], generation: int) -> Best | None:
    """The best pair so far: a pair must beat the incumbent strictly (earlier pairs win ties)."""
    for (t, s), result in zip(pairs, results, strict=True):
        m = mapped[t]
        if m is not None and better(result, best):
            best = Best(result.fitness, [int(c) for c in genotypes[t]], m.phenotype, generation,
                        result.q, result.visits, sets[s])
    return best


@dataclass
class CoevoGenerations:
    """GE trees × UMDA_c action sets, paired (Algorithm 4): one :meth:`step`, one generation."""

    config: RunConfig
    params: CoevoParams
    mapper: Mapper
    ge: GrammaticalEvolution
    umda: UMDA
    best: Best | None = None
    per_generation: int = field(init=False)

    def __post_init__(self) -> None:
        self.per_generation = _expected_pairs(self.config.ge.n_p, self.params.population,
                                              self.params.n_pairs)

    def done(self) -> int:
        """Generations told to GE (and to UMDA) so far."""
        return self.ge.next_rng_index

    def step(self, executor: Executor, on_result: Callable[[int], None]) -> dict[str, Any]:
        """Ask both, pair, evaluate, average, tell both."""
        seed, index = self.config.run.seed, self.ge.next_rng_index
        genotypes = self.ge.asked(generator(seed, "search", index))
        sets = self.umda.ask(generator(seed, "umda", index))
        mapped = [self.mapper(g) for g in genotypes]
        pairs = make_pairs(len(genotypes), len(sets), self.params.n_pairs,
                           generator(seed, "coevo_pairing", index))
        jobs = [Job.of(mapped[t], evaluation_seed(self.config, index, p),
                    sets[s]) for p, (t, s) in enumerate(pairs)]
        results: list[Evaluation] = map_jobs(executor, jobs, on_result=on_result)
        tree_fitness, set_fitness = pair_fitness(
            pairs, [r.fitness for r in results], len(genotypes), len(sets), INVALID_FITNESS,
            [m is not None for m in mapped])
        self.ge.tell(tree_fitness)
        self.umda.tell(set_fitness)
        self.best = _update_best(self.best, pairs, results, mapped, genotypes, sets, index)
        return log_row(tree_fitness, results)

    def state(self) -> dict[str, Any]:
        """Both optimisers' states and the best pair."""
        return {"ge": self.ge.state(), "umda": self.umda.state(),
                "best": None if self.best is None else self.best.to_json()}

    def summary(self, row: dict[str, Any]) -> str:
        """Best, mean and valid share of the trees."""
        return summary(row)


def _restore(config: RunConfig, params: CoevoParams, mapper: Mapper,
             bounds: Sequence[tuple[float, float]],
             saved: Saved | None, where: str) -> CoevoGenerations:
    if saved is None:
        return CoevoGenerations(config, params, mapper, GrammaticalEvolution(config.ge),
                                UMDA(params, bounds))
    return CoevoGenerations(config, params, mapper,
                            GrammaticalEvolution.from_state(config.ge, saved.part("ge")),
                            UMDA.from_state(UMDASettings(params, tuple(bounds)),
                                            saved.part("umda")),
                            read_best(saved.state, where))


def coevolve(config: RunConfig, run_dir: RunDir, *, resume: bool = False, force: bool = False,
             reporter: Reporter | None = None, clock: Callable[[], float] = time.monotonic,
             grammar: Grammar | None = None) -> RunOutcome[Best]:
    """Run (or resume) a co-evolution of trees and action sets into ``run_dir``."""
    config = with_coevo(config)
    params = config.coevo or CoevoParams()
    bounds = task_for(config).action_bounds

    def build(mapper: Mapper, saved: Saved | None) -> CoevoGenerations:
        return _restore(config, params, mapper, bounds, saved, str(run_dir.checkpoint))

    return run_episodic(config, run_dir, KIND, build, resume=resume, force=force,
                        reporter=reporter, clock=clock, grammar=grammar)
