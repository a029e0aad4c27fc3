"""What every episode evaluator shares: its checks, its lifetime, and the flat entry point.

The gymnasium ``Evaluator`` and the native ``NativeEvaluator`` must accept and refuse the
same arguments and score a run the same way; before this base they each carried a copy of
the checks, the context manager and the early-stopping window, and a worker had to probe
for the native-only entry with ``getattr``. A flat job (a genotype mapped straight to the
kernels' arrays) is part of the protocol: a backend that cannot take one says so in one
line.
"""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence
from types import TracebackType
from typing import TYPE_CHECKING, Any, Final

from dtcc.errors import ConfigError, DtccError
from dtcc.ir.nodes import Tree
from dtcc.ir.program import Features
from dtcc.rl.episodes import Seed
from dtcc.rl.qlearning import QParams
from dtcc.tasks import TaskSpec

if TYPE_CHECKING:
    from typing import Self

    from dtcc.rl.fitness import EarlyStopping, TestResult, TrainResult
    from dtcc.rl.native.flat import FlatGenome

__all__ = ["INVALID_FITNESS", "ActionTable", "EvaluatorBase"]

ActionTable = tuple[tuple[float, ...], ...]
"""Continuous actions, one row of ``s_a`` components per slot (chapter 4's action set)."""

INVALID_FITNESS: Final = -1000.0
"""Fitness of a genotype that maps to no tree (thesis: −10³, far below any real score).
Every run kind that scores episodes (discrete, continuous, team) uses this one value."""


class EvaluatorBase:
    """Trains and tests trees on one task; subclasses supply the episodes."""

    def __init__(self, task: TaskSpec, qparams: QParams | None, n_episodes: int,
                 early_stopping: EarlyStopping | None, features: Features | None) -> None:
        """Check what every backend requires and keep the settings.

        Raises:
            DtccError: The task's actions are neither discrete nor continuous (Q-learning
                leaves pick one of finitely many actions or slots).
            ConfigError: ``n_episodes`` is not positive.
        """
        if task.output_kind not in ("discrete", "continuous"):
            raise DtccError(f"task {task.id}", "Q-learning leaves need discrete actions or "
                            f"continuous slots; this task's outputs are {task.output_kind}")
        if n_episodes < 1:
            raise ConfigError("n_episodes", f"must be >= 1, got {n_episodes}")
        self.task = task
        self.qparams = qparams or QParams()
        self.n_episodes = n_episodes
        self.early_stopping = early_stopping
        self.features = features
        self._slots = task.output_kind == "continuous"

    def __enter__(self) -> Self:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.close()

    def close(self) -> None:
        """Release what the evaluator holds (environments)."""

    def train(self, tree: Tree, seed: Seed, table: ActionTable | None = None) -> TrainResult:
        """Algorithm 3's training episodes of a tree (Q-learning on)."""
        raise NotImplementedError

    def train_flat(self, genome: FlatGenome, seed: Seed,
                   table: ActionTable | None = None) -> TrainResult:
        """``train`` of a genotype mapped straight to the native kernels' arrays."""
        raise DtccError("fitness", f"{type(self).__name__} takes trees, not flat genomes; "
                        "flat jobs need the native backend")

    def evaluate(self, tree: Tree, leaf_actions: Mapping[int, int] | None, episodes: int,
                 seed: Seed, noise_sigma: float = 0.0,
                 table: ActionTable | None = None) -> TestResult:
        """Greedy test episodes (learning off), counting leaf visits."""
        raise NotImplementedError

    def fitness(self, tree: Tree | None, seed: Seed, table: ActionTable | None = None) -> float:
        """Algorithm 3's score of a tree, or ``INVALID_FITNESS`` if the genotype gave none."""
        return INVALID_FITNESS if tree is None else self.train(tree, seed, table).fitness

    def scored(self, returns: Sequence[float]) -> float:
        """The fitness of the training returns: all of them, or early stopping's window."""
        es = self.early_stopping
        window = returns[-es.delta:] if es is not None and es.score == "window" else returns
        return statistics.fmean(window)

    def check_test(self, episodes: int, noise_sigma: float) -> None:
        """A test needs at least one episode and a non-negative noise."""
        if episodes < 1 or not noise_sigma >= 0.0:
            raise ConfigError("test", f"need episodes >= 1 and noise_sigma >= 0, got "
                                      f"{episodes}, {noise_sigma}")

    def check_table(self, table: ActionTable | None, width: int) -> Any:
        """The action table a call may carry: none for discrete tasks, rows of ``width``.

        Raises:
            DtccError: A continuous task without a table (or with rows of the wrong width),
                or a discrete task given one.
        """
        if not self._slots:
            if table is not None:
                raise DtccError(f"task {self.task.id}", "a discrete task takes no action table")
            return None
        if not table or any(len(row) != width for row in table):
            raise DtccError(f"task {self.task.id}", f"needs an action table of rows of {width} "
                            "numbers (one per action component)")
        return table
