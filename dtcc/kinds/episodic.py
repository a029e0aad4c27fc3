"""The Evaluator seam of gymnasium runs, shared by discrete and co-evolution runs.

A job is small plain data (a phenotype's text, its ``SeedSequence``, the action table a
continuous tree's slots index); a :class:`FitnessWorker`, built once per worker process,
holds the environment and a parsed-tree cache and turns a job into an :class:`Evaluation`.
A :class:`GenotypeJob` carries the codons instead and the worker maps them: mapping a
1024-codon genotype and pickling its tree cost the parent about as much as a worker's
evaluation of it early in a CartPole run, serially, while both workers waited.
Also here: what both run kinds record (the best individual, the log row), their
configuration fingerprint, and the reader of the checkpoints older dtcc versions wrote.
"""

from __future__ import annotations

import copy
import functools
import statistics
import threading
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Final, Protocol

import numpy as np

from dtcc.config import RunConfig, dump_toml
from dtcc.config import fingerprint as config_fingerprint
from dtcc.errors import DtccError
from dtcc.ge.direct import DirectMapper
from dtcc.grammar import Grammar
from dtcc.ir.nodes import Tree
from dtcc.ir.program import Features, Signature
from dtcc.ir.treecache import TreeCache
from dtcc.kinds.workspace import grammar_for, task_for
from dtcc.rl import (
    INVALID_FITNESS,
    ActionTable,
    EarlyStopping,
    TrainResult,
    make_evaluator,
    resolve_backend,
    warm_up,
)
from dtcc.rl.episodes import Seed, SeedKey, SplitSeed
from dtcc.run import Generations, Reporter, RunDir, RunOutcome, Saved
from dtcc.run.plan import Plan, run_plan
from dtcc.run.rundir import rows_from_lists
from dtcc.run.seeds import key

if TYPE_CHECKING:
    from dtcc.rl.native.flat import FlatGenome
    from dtcc.tasks import TaskSpec

__all__ = ["LOG_COLUMNS", "Best", "EpisodicGenerations", "Evaluation", "FitnessWorker",
           "GenotypeJob", "Job", "Mapped", "Mapper", "TreeCache", "evaluation_seed",
           "fingerprint", "log_row", "mapper_for", "read_best", "run_episodic"]

LOG_COLUMNS = ("generation", "best", "mean", "median", "valid_share", "evaluations",
               "env_steps", "seconds")


@dataclass(frozen=True, slots=True)
class Job:
    """One fitness evaluation: what to evaluate, and its seed.

    ``flat`` holds the kernel arrays when the parent mapped the genotype straight to them
    (native backend); else ``tree`` is its tree when the parent built it directly, else the
    worker parses ``phenotype``. All three None: an invalid genotype. ``table`` is the
    action set a continuous task's slots index (co-evolution), else None.
    """

    phenotype: str | None
    seed: Seed
    table: ActionTable | None = None
    tree: Tree | None = None
    flat: FlatGenome | None = None

    @staticmethod
    def of(mapped: Mapped | None, seed: Seed,
           table: ActionTable | None = None) -> Job:
        """The job evaluating a mapped genotype (None: an invalid one)."""
        if mapped is None:
            return Job(None, seed, table)
        if mapped.flat is not None:  # the text is not needed to evaluate: not made here
            return Job(None, seed, table, None, mapped.flat)
        return Job(mapped.phenotype, seed, table, mapped.tree)


@dataclass(frozen=True, slots=True)
class GenotypeJob:
    """One fitness evaluation whose worker maps the genotype itself.

    This is what crosses the pipe for every individual, so it holds bytes and ints only:
    the codons in the narrowest unsigned type that holds ``codon_max`` (2 bytes each for the
    thesis' 40 000, not 8), and the individual's place, from which the worker draws the seed
    the parent would have (``evaluation_seed``). A generation of 200 jobs with 1024-codon
    arrays and seed objects took about 5 ms to pickle and as long to unpickle; these, 1 ms.
    """

    codons: bytes
    dtype: str
    generation: int
    index: int

    @staticmethod
    def of(genotype: np.ndarray[Any, Any], codon_max: int, generation: int,
           index: int) -> GenotypeJob:
        """The job for individual ``index`` of ``generation`` (codons below ``codon_max``)."""
        dtype = _codon_dtype(codon_max)
        return GenotypeJob(genotype.astype(dtype).tobytes(), dtype.str, generation, index)

    def genotype(self) -> np.ndarray[Any, Any]:
        """The codons as the parent's ``int64`` array."""
        return np.frombuffer(self.codons, self.dtype).astype(np.int64)

    def __reduce__(self) -> tuple[type[GenotypeJob], tuple[bytes, str, int, int]]:
        """Pickle as the four fields (a slotted dataclass's default state is slower)."""
        return GenotypeJob, (self.codons, self.dtype, self.generation, self.index)


@functools.lru_cache(maxsize=8)
def _codon_dtype(codon_max: int) -> np.dtype[Any]:
    """The narrowest unsigned integer type that holds every codon below ``codon_max``."""
    for kind in (np.uint8, np.uint16, np.uint32):
        if codon_max - 1 <= np.iinfo(kind).max:
            return np.dtype(kind)
    return np.dtype(np.int64)


class Mapped:
    """A genotype's phenotype text, its tree when built directly, its arrays when flat.

    With flat arrays the text is made on first use (for a new best, say), by the direct
    mapper from the genotype: most individuals never need it.
    """

    __slots__ = ("_text", "flat", "tree")

    def __init__(self, phenotype: str | Callable[[], str], tree: Tree | None = None,
                 flat: FlatGenome | None = None) -> None:
        self._text, self.tree, self.flat = phenotype, tree, flat

    @property
    def phenotype(self) -> str:
        """The phenotype text (the derivation's terminals)."""
        if not isinstance(self._text, str):
            self._text = self._text()
        return self._text


@dataclass(frozen=True, slots=True)
class Evaluation:
    """A worker's answer: fitness, the learned leaf tables and the steps it cost."""

    fitness: float
    q: tuple[tuple[float, ...], ...] = ()
    visits: tuple[tuple[int, ...], ...] = ()
    steps: int = 0


class FitnessWorker:
    """What each worker process holds: one environment, reused for every job.

    ``mapper`` maps the genotypes of :class:`GenotypeJob` s; the run passes its own, which a
    forked worker inherits as it is (a spawned or Dask worker gets a pickled copy), so no
    worker loads the grammar again; each worker takes its own buffers of it
    (:meth:`Mapper.own`). Without one it is built on the first such job.
    """

    def __init__(self, config: RunConfig, mapper: Mapper | None = None) -> None:
        self._config = config
        self._mapper = None if mapper is None else mapper.own()
        task = task_for(config)
        delta = config.fitness.early_stopping
        early = EarlyStopping(delta, config.fitness.early_stopping_score) if delta else None
        self._evaluator = make_evaluator(task, config.qlearning, config.fitness.episodes,
                                         early, Features(config.task.features),
                                         config.fitness.backend)
        self._trees = TreeCache(task.signature, config.grammar.path)

    def close(self) -> None:
        """Release the environment."""
        self._evaluator.close()

    def __call__(self, job: Job | GenotypeJob) -> Evaluation:
        """Train the job's tree and report its fitness (−1000 for an invalid genotype)."""
        if isinstance(job, GenotypeJob):
            if self._mapper is None:
                self._mapper = mapper_for(self._config)
            job = Job.of(self._mapper(job.genotype()),
                         evaluation_seed(self._config, job.generation, job.index))
        if job.flat is not None:
            done = self._evaluator.train_flat(job.flat, job.seed, job.table)
            return Evaluation(done.fitness, done.q, done.visits, done.steps)
        if job.phenotype is None:
            return Evaluation(INVALID_FITNESS)
        tree = job.tree if job.tree is not None else self._trees(job.phenotype)
        if tree is None:  # deeper than dtcc.ir.limits: not a tree any target can hold
            return Evaluation(INVALID_FITNESS)
        result: TrainResult = self._evaluator.train(tree, job.seed, job.table)
        return Evaluation(result.fitness, result.q, result.visits, result.steps)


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


def better(result: Evaluation, best: Best | None) -> bool:
    """Whether an evaluation beats the best so far (an invalid one never does)."""
    return result.fitness > INVALID_FITNESS and (best is None or result.fitness > best.fitness)


class Mapper:
    """Genotype → phenotype text (and, where the grammar allows, its tree) in the parent.

    With ``task`` and a grammar of the thesis' shape, ``dtcc.ge.direct`` builds the tree in
    the same derivation walk, so workers need not read the text back; otherwise the tree is
    None and the workers parse the text (``TreeCache``). With ``flat`` as well (the run
    evaluates natively), ``dtcc.ge.genomap`` maps straight to the kernels' arrays and
    the text waits until asked for.
    """

    def __init__(self, grammar: Grammar, max_wraps: int, task: Signature | None = None,
                 flat: bool = False) -> None:
        self.grammar, self.max_wraps = grammar, max_wraps
        self.direct = None if task is None else DirectMapper.of(grammar, task)
        self.flat: Any = None
        self._defer: object = None
        if flat and self.direct is not None:
            from dtcc.ge.genomap import DEFER, FlatMapper  # numba: native runs only

            self.flat, self._defer = FlatMapper.of(self.direct, max_wraps), DEFER

    def __call__(self, genotype: np.ndarray[Any, Any]) -> Mapped | None:
        """The phenotype, or None for a genotype that maps to nothing."""
        if self.flat is not None:
            got = self.flat(genotype)
            if got is None:
                return None
            if got is not self._defer:  # the arrays: the text waits until asked for
                kept = np.array(genotype)  # GE may reuse the array before the text is asked for
                return Mapped(lambda: self._text(kept), None, got)
        if self.direct is not None:
            built = self.direct(genotype, self.max_wraps)
            return None if built is None else Mapped(*built)
        mapping = self.grammar.map(genotype, max_wraps=self.max_wraps)
        return None if mapping is None else Mapped(mapping.phenotype, None)

    def own(self) -> Mapper:
        """This mapper for one more worker: the same grammar and tables, its own buffers."""
        twin = copy.copy(self)
        if self.flat is not None:
            twin.flat = self.flat.fresh()
        return twin

    def warm_up(self) -> None:
        """Load the flat mapper's compiled code (if any) before workers fork; see FlatMapper."""
        if self.flat is not None:
            self.flat.warm_up()

    def _text(self, genotype: np.ndarray[Any, Any]) -> str:
        """The phenotype text of a genotype the flat mapper mapped (so it maps)."""
        assert self.direct is not None
        built = self.direct(genotype, self.max_wraps)
        assert built is not None
        return built[0]


def mapper_for(config: RunConfig, grammar: Grammar | None = None) -> Mapper:
    """The mapper of a gymnasium run: direct trees where the grammar allows, flat if native.

    ``grammar`` is the run's, when the caller already loaded it.
    """
    task, features = task_for(config), Features(config.task.features)
    if grammar is None:
        grammar = grammar_for(config, task)
    native = resolve_backend(config.fitness.backend, task, features) == "native"
    return Mapper(grammar, config.grammar.max_wraps, task.signature, flat=native)


def log_row(fitness: list[float], results: list[Evaluation]) -> dict[str, Any]:
    """A generation's log figures: population fitness plus what its evaluations cost."""
    valid = [f for f in fitness if f > INVALID_FITNESS]
    told = [r for r in results if r.fitness > INVALID_FITNESS]
    return {"best": max(fitness),
            "mean": statistics.fmean(valid) if valid else INVALID_FITNESS,
            "median": statistics.median(valid) if valid else INVALID_FITNESS,
            "valid_share": len(told) / len(results) if results else 0.0,
            "evaluations": len(results), "env_steps": sum(r.steps for r in results)}


def summary(row: dict[str, Any]) -> str:
    """The progress text of a log row."""
    return (f"best {row['best']:.2f}  mean {row['mean']:.2f}  "
            f"valid {row['valid_share']:.0%}")


def evaluation_seed(config: RunConfig, generation: int, index: int) -> Seed:
    """The seed of evaluation ``index`` of ``generation`` (an individual, or a pair).

    By default everything descends from ``(1, generation, index)``; ``[fitness]
    episode_seeds = "fixed"`` takes the training episodes, and ``exploration_seeds =
    "fixed"`` the Q-learning stream, from the run's one ``(5,)`` root instead, so every
    evaluation shares them and a tree's fitness is a function of the tree alone.
    """
    seed, fitness = config.run.seed, config.fitness
    own = SeedKey(seed, key("evaluation", generation, index))
    shared = SeedKey(seed, key("shared_evaluation"))
    episodes = shared if fitness.episode_seeds == "fixed" else own
    learning = shared if fitness.exploration_seeds == "fixed" else own
    return episodes if episodes is learning else SplitSeed(episodes, learning)


_ADDED: Final = ('episode_seeds = "fresh"', 'exploration_seeds = "fresh"')
"""``[fitness]`` lines of settings added after runs existed, at their defaults: left out of
the identity so that those runs (which ran with these defaults) still resume."""


def fingerprint(config: RunConfig) -> str:
    """The identity a checkpoint records; the backend may differ too (same numbers)."""
    text = config_fingerprint(config, dump_toml, fitness=replace(config.fitness, backend="auto"))
    return "\n".join(line for line in text.split("\n") if line not in _ADDED)


def _legacy(data: dict[str, Any]) -> tuple[str, Saved] | None:
    """A ``dtcc.checkpoint/1`` file (dtcc 0.1 before the run framework), read as today's."""
    if data.get("format") != "dtcc.checkpoint/1":
        return None
    state: dict[str, Any] = {key: data[key] for key in ("ge", "best", "umda") if key in data}
    if "ge" not in state or "best" not in state:
        raise DtccError("checkpoint", "corrupted checkpoint (no ge or best state)")
    return str(data.get("config")), Saved(state, rows_from_lists(data.get("log"), LOG_COLUMNS,
                                                                 "checkpoint"))


class EpisodicGenerations(Generations, Protocol):
    """A gymnasium run kind's generations: they also keep the best individual."""

    best: Best | None


def run_episodic(config: RunConfig, run_dir: RunDir, kind: str,
                 build: Callable[[Mapper, Saved | None], EpisodicGenerations], *,
                 resume: bool, force: bool, reporter: Reporter | None,
                 clock: Callable[[], float], grammar: Grammar | None) -> RunOutcome[Best]:
    """What every gymnasium run kind does around its generations: resolve, open, drive.

    ``build`` composes the kind's search from the mapper and the saved state (None for a
    new run); the rest — grammar, run directory, workers holding a ``FitnessWorker`` —
    is the same for all of them. ``grammar`` is the one ``grammar_for(config, task)``
    already gave the caller (it is loaded and checked here otherwise).
    """
    task, features = task_for(config), Features(config.task.features)
    mapper = mapper_for(config, grammar)
    plan = Plan(kind, dump_toml(config), fingerprint(config), config.run.generations,
                config.run.workers, lambda saved: build(mapper, saved), FitnessWorker,
                (config, mapper), legacy=_legacy,
                prepare=lambda reporter: _warm_up(config, task, features, reporter, mapper))
    return run_plan(plan, run_dir, resume=resume, force=force, reporter=reporter, clock=clock)


COMPILING = ("compiling the native kernels once (about a minute); later runs load them "
             "from numba's cache")
"""What a run says when the kernels take long to load: the first native run compiles them."""


def _warm_up(config: RunConfig, task: TaskSpec, features: Features, reporter: Reporter,
             mapper: Mapper | None = None, after: float = 2.0) -> float:
    """Compile (or load) the native kernels and the mapper's here, so forked workers inherit them.

    A first run compiles for about a minute and would print nothing meanwhile; if loading
    takes more than ``after`` seconds the reporter says why.
    """
    timer = threading.Timer(after, reporter.note, (COMPILING,))
    timer.daemon = True
    timer.start()
    try:
        seconds = warm_up(config.fitness.backend, task, features)
        if mapper is not None:
            mapper.warm_up()
        return seconds
    finally:
        timer.cancel()


def read_best(state: dict[str, Any], where: str) -> Best | None:
    """The checkpoint's best individual (None before any valid one was seen)."""
    data = state.get("best")
    if data is None:
        return None
    try:
        return Best.from_json(data)
    except (KeyError, TypeError, ValueError, IndexError, OverflowError) as exc:
        raise DtccError(where, f"corrupted checkpoint (best: {exc})") from None
