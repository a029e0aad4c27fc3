"""The evolve loop (thesis Algorithm 1): GE proposes genotypes, workers train their trees.

Data flows one way: genotype → grammar mapping → phenotype text → typed IR tree → worker
(Q-learning episodes) → fitness → GE. The loop owns the run directory: every generation
ends with an atomic checkpoint, so a run killed at any moment resumes exactly where the
last checkpoint left it, and — because every random draw comes from a ``SeedSequence``
keyed by (seed, generation, individual) — ends identical to an uninterrupted run, with any
number of workers.
"""

from __future__ import annotations

import signal
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from types import FrameType
from typing import Any

import numpy as np

from dtcc.config import RunConfig
from dtcc.errors import ConfigError, DtccError
from dtcc.ge import GrammaticalEvolution
from dtcc.grammar import Grammar
from dtcc.ir import parse
from dtcc.ir.nodes import Tree
from dtcc.ir.program import Features
from dtcc.parallel import make_executor, map_jobs
from dtcc.rl import INVALID_FITNESS, ActionTable, EarlyStopping, Evaluator, TrainResult
from dtcc.tasks import TaskSpec
from dtcc.workspace import Checkpoint, RunDir, grammar_for, task_for

__all__ = ["Best", "Evaluation", "FitnessWorker", "Job", "LogRow", "Mapper", "Reporter",
           "RunOutcome", "StopFlag", "evolve", "log_row"]

# SeedSequence spawn keys: (0, g) drives GE in generation g; (1, g, i) individual i's
# training; (2,) the final test.
_GE, _INDIVIDUAL = 0, 1


@dataclass(frozen=True, slots=True)
class Job:
    """One fitness evaluation: a phenotype (None for an invalid genotype) and its seed.

    ``table`` is the action set a continuous task's slots index (co-evolution), else None.
    """

    phenotype: str | None
    seed: np.random.SeedSequence
    table: ActionTable | None = None


@dataclass(frozen=True, slots=True)
class Evaluation:
    """A worker's answer: fitness, the learned leaf tables and the steps it cost."""

    fitness: float
    q: tuple[tuple[float, ...], ...] = ()
    visits: tuple[tuple[int, ...], ...] = ()
    steps: int = 0


class FitnessWorker:
    """What each worker process holds: one environment, reused for every job."""

    def __init__(self, config: RunConfig) -> None:
        task = task_for(config)
        delta = config.fitness.early_stopping
        early = EarlyStopping(delta) if delta else None
        self._evaluator = Evaluator(task, config.qlearning, config.fitness.episodes, early,
                                    Features(config.task.features))
        self._trees = TreeCache(task, config.grammar.path)

    def close(self) -> None:
        """Release the environment."""
        self._evaluator.close()

    def __call__(self, job: Job) -> Evaluation:
        """Train the job's tree and report its fitness (−1000 for an invalid genotype)."""
        if job.phenotype is None:
            return Evaluation(INVALID_FITNESS)
        tree = self._trees(job.phenotype)
        result: TrainResult = self._evaluator.train(tree, job.seed, job.table)
        return Evaluation(result.fitness, result.q, result.visits, result.steps)


@dataclass(frozen=True, slots=True)
class LogRow:
    """One line of ``log.csv``."""

    generation: int
    best: float
    mean: float
    median: float
    valid_share: float
    evaluations: int
    env_steps: int
    seconds: float

    def as_list(self) -> list[Any]:
        """Values in column order."""
        return [self.generation, self.best, self.mean, self.median, self.valid_share,
                self.evaluations, self.env_steps, round(self.seconds, 3)]


LOG_COLUMNS = ("generation", "best", "mean", "median", "valid_share", "evaluations",
               "env_steps", "seconds")


@dataclass(frozen=True)
class Best:
    """The best individual seen so far, with what its leaves learned.

    For co-evolution it is the best *pair*: ``actions`` holds its action set (one row per
    slot); discrete runs leave it empty and never write it, so their checkpoints are as
    they always were.
    """

    fitness: float
    genotype: list[int]
    phenotype: str
    generation: int
    q: tuple[tuple[float, ...], ...] = ()
    visits: tuple[tuple[int, ...], ...] = ()
    actions: ActionTable = ()

    def to_json(self) -> dict[str, Any]:
        """Plain JSON for the checkpoint."""
        data: dict[str, Any] = {
            "fitness": self.fitness, "genotype": self.genotype, "phenotype": self.phenotype,
            "generation": self.generation, "q": [list(r) for r in self.q],
            "visits": [list(r) for r in self.visits]}
        if self.actions:
            data["actions"] = [list(r) for r in self.actions]
        return data

    @staticmethod
    def from_json(data: dict[str, Any]) -> Best:
        """Inverse of ``to_json`` (the checkpoint reader validates the shape first)."""
        return Best(float(data["fitness"]), [int(c) for c in data["genotype"]],
                    str(data["phenotype"]), int(data["generation"]),
                    tuple(tuple(float(v) for v in r) for r in data["q"]),
                    tuple(tuple(int(v) for v in r) for r in data["visits"]),
                    tuple(tuple(float(v) for v in r) for r in data.get("actions", [])))


class Reporter:
    """Progress callbacks; the CLI draws them with rich, tests leave them silent."""

    def start(self, total: int, done: int, population: int) -> None:
        """Called once: generations to run in all, already done, individuals each."""

    def evaluated(self, count: int) -> None:
        """Called as evaluations of the current generation finish."""

    def generation(self, row: LogRow, best: Best | None) -> None:
        """Called after each generation's checkpoint is written."""

    def stop(self) -> None:
        """Called when the loop ends, normally or not."""


@dataclass
class RunOutcome:
    """How the search ended: the run directory, the best individual, and whether it finished."""

    run_dir: RunDir
    best: Best | None
    finished: bool
    rows: list[LogRow] = field(default_factory=list)


class StopFlag:
    """First Ctrl-C: finish this generation and its checkpoint; second: stop now."""

    def __init__(self) -> None:
        self.requested = False
        self._previous: Any = None

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __enter__(self) -> StopFlag:
        try:
            self._previous = signal.signal(signal.SIGINT, self._handle)
        except ValueError:  # not the main thread: no signal handling
            self._previous = None
        return self

    def __exit__(self, *exc: object) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)


class Mapper:
    """Genotype → phenotype text in the parent; parsing happens in the workers."""

    def __init__(self, grammar: Grammar, max_wraps: int) -> None:
        self.grammar, self.max_wraps = grammar, max_wraps

    def __call__(self, genotype: np.ndarray[Any, Any]) -> str | None:
        """The phenotype, or None for a genotype that maps to nothing."""
        mapping = self.grammar.map(genotype, max_wraps=self.max_wraps)
        return None if mapping is None else mapping.phenotype


class TreeCache:
    """Phenotype text → typed tree, cached (populations repeat phenotypes a lot).

    It lives in each worker, so the parsing — a large share of a generation's cost for
    1024-codon genotypes — runs in parallel rather than in the parent.
    """

    def __init__(self, task: TaskSpec, grammar_name: str) -> None:
        self.task, self.grammar_name = task, grammar_name
        self._cache: dict[str, Tree] = {}

    def __call__(self, text: str) -> Tree:
        """The tree of a phenotype (an error naming the grammar if the DSL rejects it)."""
        tree = self._cache.get(text)
        if tree is None:
            try:
                tree = parse(text, self.task.signature)
            except DtccError as exc:
                raise DtccError(f"grammar {self.grammar_name}",
                                f"produced a phenotype the policy DSL rejects: {exc}") from exc
            if len(self._cache) > 50_000:
                self._cache.clear()
            self._cache[text] = tree
        return tree


def log_row(generation: int, fitness: list[float], results: list[Evaluation],
            seconds: float) -> LogRow:
    """The log line of a generation: population fitness plus what its evaluations cost."""
    valid = [f for f in fitness if f > INVALID_FITNESS]
    told = [r for r in results if r.fitness > INVALID_FITNESS]
    return LogRow(
        generation=generation, best=max(fitness),
        mean=statistics.fmean(valid) if valid else INVALID_FITNESS,
        median=statistics.median(valid) if valid else INVALID_FITNESS,
        valid_share=len(told) / len(results) if results else 0.0,
        evaluations=len(results), env_steps=sum(r.steps for r in results), seconds=seconds,
    )


def _generation(ge: GrammaticalEvolution, mapper: Mapper, executor: Any, config: RunConfig,
                reporter: Reporter, best: Best | None) -> tuple[list[Evaluation], Best | None]:
    """Ask, map, evaluate, tell; returns the evaluations and the updated best individual."""
    index, seed = ge.next_rng_index, config.run.seed
    if ge.awaiting_fitness:
        genotypes = ge.pending()
    else:
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_GE, index)))
        genotypes = ge.ask(rng)
    mapped = [mapper(g) for g in genotypes]
    jobs = [Job(m, np.random.SeedSequence(seed, spawn_key=(_INDIVIDUAL, index, i)))
            for i, m in enumerate(mapped)]
    results: list[Evaluation] = map_jobs(executor, jobs, on_result=reporter.evaluated)
    ge.tell([r.fitness for r in results])
    for result, m, genotype in zip(results, mapped, genotypes, strict=True):
        if m is not None and (best is None or result.fitness > best.fitness):
            best = Best(result.fitness, [int(c) for c in genotype], m, index, result.q,
                        result.visits)
    return results, best


def evolve(config: RunConfig, run_dir: RunDir, *, resume: bool = False,
           reporter: Reporter | None = None,
           clock: Callable[[], float] = time.monotonic) -> RunOutcome:
    """Run (or resume) the search described by ``config`` into ``run_dir``.

    A continuous task is handed to the co-evolution loop (``dtcc.coevo.loop.coevolve``),
    which shares this module's run machinery.
    """
    reporter = reporter or Reporter()
    task = task_for(config)
    if task.output_kind == "continuous":
        from dtcc.coevo.loop import coevolve

        return coevolve(config, run_dir, resume=resume, reporter=reporter, clock=clock)
    if config.coevo is not None:
        raise ConfigError("coevo", f"co-evolves continuous action sets, but {task.id}'s "
                          "actions are discrete; remove the [coevo] table")
    grammar = grammar_for(config, task)
    mapper = Mapper(grammar, config.grammar.max_wraps)
    state = run_dir.read_checkpoint(config) if resume else None
    if state is None:
        run_dir.start(config)
    ge = (GrammaticalEvolution.from_state(config.ge, state.ge) if state
          else GrammaticalEvolution(config.ge))
    best, rows = (state.best, list(state.rows)) if state else (None, [])
    elapsed0 = rows[-1].seconds if rows else 0.0
    started = clock()
    total = config.run.generations + 1
    reporter.start(total, ge.next_rng_index if state else 0, config.ge.n_p)
    try:
        with StopFlag() as stop, make_executor(config.run.workers, FitnessWorker,
                                                (config,)) as executor:
            while ge.next_rng_index < total and not stop.requested:
                generation = ge.next_rng_index
                results, best = _generation(ge, mapper, executor, config, reporter, best)
                rows.append(log_row(generation, ge.fitness.tolist(), results,
                                 elapsed0 + clock() - started))
                run_dir.write_checkpoint(Checkpoint(ge.state(), best, tuple(rows)), rows[-1])
                reporter.generation(rows[-1], best)
    finally:
        reporter.stop()
    return RunOutcome(run_dir, best, ge.next_rng_index >= total, rows)
