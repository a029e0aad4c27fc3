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
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from dtcc.coevo.pairing import Pair, make_pairs, pair_fitness
from dtcc.coevo.params import CoevoParams
from dtcc.coevo.umda import UMDA
from dtcc.config import RunConfig
from dtcc.errors import DtccError
from dtcc.evolve import (
    Best,
    Evaluation,
    FitnessWorker,
    Job,
    LogRow,
    Mapper,
    Reporter,
    RunOutcome,
    StopFlag,
    log_row,
)
from dtcc.ge import GrammaticalEvolution
from dtcc.parallel import make_executor, map_jobs
from dtcc.rl import INVALID_FITNESS, ActionTable
from dtcc.tasks import TaskSpec
from dtcc.workspace import Checkpoint, RunDir, grammar_for, task_for

__all__ = ["coevolve", "with_coevo"]

_GE, _PAIR, _UMDA, _PAIRING = 0, 1, 3, 4


def with_coevo(config: RunConfig) -> RunConfig:
    """The configuration with the ``[coevo]`` defaults filled in (what the run records)."""
    return config if config.coevo is not None else replace(config, coevo=CoevoParams())


def _expected_pairs(n_trees: int, n_sets: int, n_pairs: int) -> int:
    """Pairs per generation on average (random pairs plus expected extras), for progress."""
    missing_trees = n_trees * (1 - 1 / n_trees) ** n_pairs
    missing_sets = n_sets * (1 - 1 / n_sets) ** (n_pairs + missing_trees)
    return int(round(n_pairs + missing_trees + missing_sets))


@dataclass
class _State:
    """What one generation reads and updates."""

    ge: GrammaticalEvolution
    umda: UMDA
    best: Best | None


def _rng(seed: int, *key: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))


def _ask(state: _State, seed: int) -> tuple[list[Any], list[ActionTable]]:
    index = state.ge.next_rng_index
    trees = state.ge.pending() if state.ge.awaiting_fitness else state.ge.ask(
        _rng(seed, _GE, index))
    return trees, state.umda.ask(_rng(seed, _UMDA, index))


def _update_best(best: Best | None, pairs: list[Pair], results: list[Evaluation],
                 mapped: list[str | None], genotypes: list[Any],
                 sets: list[ActionTable], generation: int) -> Best | None:
    """The best pair so far: a pair must beat the incumbent strictly (earlier pairs win ties)."""
    for (t, s), result in zip(pairs, results, strict=True):
        m = mapped[t]
        if m is not None and (best is None or result.fitness > best.fitness):
            best = Best(result.fitness, [int(c) for c in genotypes[t]], m, generation,
                        result.q, result.visits, sets[s])
    return best


def _generation(state: _State, mapper: Mapper, executor: Any, config: RunConfig,
                reporter: Reporter) -> tuple[list[Evaluation], list[float]]:
    """Algorithm 4 once: ask both, pair, evaluate, average, tell both.

    Returns:
        The pair evaluations (in pair order) and the trees' fitness.
    """
    seed, index = config.run.seed, state.ge.next_rng_index
    params = config.coevo or CoevoParams()
    genotypes, sets = _ask(state, seed)
    mapped = [mapper(g) for g in genotypes]
    pairs = make_pairs(len(genotypes), len(sets), params.n_pairs, _rng(seed, _PAIRING, index))
    jobs = [Job(mapped[t], np.random.SeedSequence(seed, spawn_key=(_PAIR, index, p)), sets[s])
            for p, (t, s) in enumerate(pairs)]
    results: list[Evaluation] = map_jobs(executor, jobs, on_result=reporter.evaluated)
    tree_fitness, set_fitness = pair_fitness(
        pairs, [r.fitness for r in results], len(genotypes), len(sets), INVALID_FITNESS,
        [m is not None for m in mapped])
    state.ge.tell(tree_fitness)
    state.umda.tell(set_fitness)
    state.best = _update_best(state.best, pairs, results, mapped, genotypes, sets, index)
    return results, tree_fitness


def _restore(config: RunConfig, run_dir: RunDir, task: TaskSpec, resume: bool
             ) -> tuple[_State, list[LogRow]]:
    params = config.coevo or CoevoParams()
    saved = run_dir.read_checkpoint(config) if resume else None
    if saved is None:
        run_dir.start(config)
        return _State(GrammaticalEvolution(config.ge), UMDA(params, task.action_bounds),
                      None), []
    if saved.umda is None:
        raise DtccError(str(run_dir.checkpoint), "holds no action-set (UMDA) state; it was "
                        "not written by a co-evolution run")
    return _State(GrammaticalEvolution.from_state(config.ge, saved.ge),
                  UMDA.from_state(params, task.action_bounds, saved.umda), saved.best
                  ), list(saved.rows)


def coevolve(config: RunConfig, run_dir: RunDir, *, resume: bool = False,
             reporter: Reporter | None = None,
             clock: Callable[[], float] = time.monotonic) -> RunOutcome:
    """Run (or resume) a co-evolution of trees and action sets into ``run_dir``."""
    reporter = reporter or Reporter()
    config = with_coevo(config)
    params = config.coevo or CoevoParams()
    task = task_for(config)
    mapper = Mapper(grammar_for(config, task), config.grammar.max_wraps)
    state, rows = _restore(config, run_dir, task, resume)
    elapsed0, started = (rows[-1].seconds if rows else 0.0), clock()
    total = config.run.generations + 1
    reporter.start(total, state.ge.next_rng_index if rows else 0,
                   _expected_pairs(config.ge.n_p, params.population, params.n_pairs))
    try:
        with StopFlag() as stop, make_executor(config.run.workers, FitnessWorker,
                                               (config,)) as executor:
            while state.ge.next_rng_index < total and not stop.requested:
                generation = state.ge.next_rng_index
                results, fitness = _generation(state, mapper, executor, config, reporter)
                rows.append(log_row(generation, fitness, results, elapsed0 + clock() - started))
                run_dir.write_checkpoint(Checkpoint(state.ge.state(), state.best, tuple(rows),
                                                    state.umda.state()), rows[-1])
                reporter.generation(rows[-1], state.best)
    finally:
        reporter.stop()
    return RunOutcome(run_dir, state.best, state.ge.next_rng_index >= total, rows)
