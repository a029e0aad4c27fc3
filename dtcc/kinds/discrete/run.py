"""Discrete GE + Q-learning runs (thesis Algorithm 1).

The discrete run kind is the run framework's four seams and nothing else: GE as the Search
(``dtcc.ge``), :class:`~dtcc.kinds.episodic.FitnessWorker` as the Evaluator (Q-learning episodes),
``dtcc.run.executor`` for where they run, and ``dtcc.run.RunDir`` for the directory.

Data flows one way: genotype → (in the worker) grammar mapping → phenotype text and
(``dtcc.ge.direct``, for grammars of the thesis' shape) its typed IR tree, built in the same
walk; otherwise the worker parses the text → Q-learning episodes → fitness → GE.
Randomness, under the run's ``SeedSequence(seed)``: ``(0, g)`` GE in generation ``g``,
``(1, g, i)`` individual ``i``'s training, ``(2,)`` the final test.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any

from dtcc.config import RunConfig
from dtcc.errors import ConfigError
from dtcc.ge import GrammaticalEvolution
from dtcc.grammar import Grammar
from dtcc.kinds.episodic import (
    Best,
    Evaluation,
    GenotypeJob,
    Mapper,
    better,
    log_row,
    read_best,
    run_episodic,
    summary,
)
from dtcc.kinds.workspace import task_for
from dtcc.run import Reporter, RunDir, RunOutcome, Saved, map_jobs
from dtcc.run.seeds import generator

__all__ = ["KIND", "RunOutcome", "evolve"]

KIND = "discrete"


@dataclass
class DiscreteGenerations:
    """GE × Q-learning episodes: one call of :meth:`step` is one generation."""

    config: RunConfig
    mapper: Mapper
    ge: GrammaticalEvolution
    best: Best | None = None
    per_generation: int = field(init=False)

    def __post_init__(self) -> None:
        self.per_generation = self.config.ge.n_p

    def done(self) -> int:
        """Generations told to GE so far."""
        return self.ge.next_rng_index

    def step(self, executor: Executor, on_result: Callable[[int], None]) -> dict[str, Any]:
        """Ask, evaluate (the workers map), tell; keep the best individual.

        The parent maps only a new best, for its text: mapping all ``n_p`` here was the
        serial part that kept two workers from halving a generation.
        """
        index, seed = self.ge.next_rng_index, self.config.run.seed
        rng = generator(seed, "search", index)
        genotypes = self.ge.asked(rng)
        codon_max = self.config.ge.codon_max
        jobs = [GenotypeJob.of(g, codon_max, index, i) for i, g in enumerate(genotypes)]
        results: list[Evaluation] = map_jobs(executor, jobs, on_result=on_result)
        self.ge.tell([r.fitness for r in results])
        for result, genotype in zip(results, genotypes, strict=True):
            if better(result, self.best):  # so it mapped: an unmappable one is never better
                mapped = self.mapper(genotype)
                assert mapped is not None
                self.best = Best(result.fitness, [int(c) for c in genotype], mapped.phenotype,
                                 index, result.q, result.visits)
        return log_row(self.ge.fitness.tolist(), results)

    def state(self) -> dict[str, Any]:
        """GE's state and the best individual."""
        return {"ge": self.ge.state(),
                "best": None if self.best is None else self.best.to_json()}

    def summary(self, row: dict[str, Any]) -> str:
        """Best, mean and valid share."""
        return summary(row)


def evolve(config: RunConfig, run_dir: RunDir, *, resume: bool = False, force: bool = False,
           reporter: Reporter | None = None, clock: Callable[[], float] = time.monotonic,
           grammar: Grammar | None = None) -> RunOutcome[Best]:
    """Run (or resume) the search ``config`` describes into ``run_dir``.

    A task with continuous actions is the continuous kind's (``dtcc.kinds.registry.evolve``
    picks the kind for library callers).
    """
    task = task_for(config)
    if task.output_kind == "continuous":
        raise ConfigError("task.env", f"{task.id} has continuous actions: it is a continuous "
                          "run (thesis chapter 4), not a discrete one")
    if config.coevo is not None:
        raise ConfigError("coevo", f"co-evolves continuous action sets, but {task.id}'s "
                          "actions are discrete; remove the [coevo] table")
    def build(mapper: Mapper, saved: Saved | None) -> DiscreteGenerations:
        if saved is None:
            return DiscreteGenerations(config, mapper, GrammaticalEvolution(config.ge))
        return DiscreteGenerations(config, mapper,
                                   GrammaticalEvolution.from_state(config.ge, saved.part("ge")),
                                   read_best(saved.state, str(run_dir.checkpoint)))

    return run_episodic(config, run_dir, KIND, build, resume=resume, force=force,
                        reporter=reporter, clock=clock, grammar=grammar)
