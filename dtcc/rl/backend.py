"""Which evaluator runs a run's episodes: gymnasium's environments or the native kernels.

Both give the same numbers for the same seed (``tests/rl/native`` holds them to it), so
the choice is about speed only and never part of a run's identity: a run may be resumed
on the other backend. ``auto`` takes the native kernels where the task has one and numba
is installed (``pip install "dtcc[native]"``), gymnasium otherwise.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Mapping
from typing import TYPE_CHECKING, Final, Literal, Protocol

from dtcc.errors import ConfigError
from dtcc.ir.nodes import Tree
from dtcc.ir.program import Features
from dtcc.rl.episodes import Seed
from dtcc.rl.fitness import (
    ActionTable,
    EarlyStopping,
    Evaluator,
    TestResult,
    TrainResult,
)
from dtcc.rl.native import ENV_CODES, native_code
from dtcc.rl.qlearning import QParams
from dtcc.tasks import TaskSpec

if TYPE_CHECKING:
    from dtcc.rl.native.flat import FlatGenome

__all__ = ["BACKENDS", "Backend", "EpisodeEvaluator", "evaluate_greedy", "make_evaluator",
           "numba_installed", "resolve_backend", "train", "warm_up"]

Backend = Literal["auto", "native", "gymnasium"]
BACKENDS: Final = ("auto", "native", "gymnasium")


class EpisodeEvaluator(Protocol):
    """What both backends' evaluators offer (``Evaluator`` and ``NativeEvaluator``)."""

    def train(self, tree: Tree, seed: Seed,
              table: ActionTable | None = None) -> TrainResult:
        """Algorithm 3's training episodes of a tree (Q-learning on)."""
        ...

    def evaluate(self, tree: Tree, leaf_actions: Mapping[int, int] | None, episodes: int,
                 seed: Seed, noise_sigma: float = 0.0,
                 table: ActionTable | None = None) -> TestResult:
        """Greedy test episodes (learning off), counting leaf visits."""
        ...

    def train_flat(self, genome: FlatGenome, seed: Seed,
                   table: ActionTable | None = None) -> TrainResult:
        """``train`` of a genotype mapped straight to the native kernels' arrays."""
        ...

    def close(self) -> None:
        """Release what the evaluator holds (environments)."""
        ...


def numba_installed() -> bool:
    """Whether the native backend's dependency is importable."""
    return importlib.util.find_spec("numba") is not None


def resolve_backend(backend: str, task: TaskSpec, features: Features | None
                    ) -> Literal["native", "gymnasium"]:
    """The backend a run uses.

    Raises:
        ConfigError: An unknown name, or ``native`` for a task without a native form or
            without numba installed.
    """
    if backend not in BACKENDS:
        raise ConfigError("fitness.backend", f"must be one of {', '.join(BACKENDS)}, "
                                             f"got {backend!r}")
    supported = native_code(task, features) is not None
    if backend == "gymnasium" or (backend == "auto" and not (supported and numba_installed())):
        return "gymnasium"
    if not supported:
        stage = "identity" if features is None else features.kind
        raise ConfigError("fitness.backend", f"'native' has no kernel for {task.id} with "
                          f"features {stage!r}; native tasks: {', '.join(ENV_CODES)} (default "
                          "arguments, features identity or minmax); use 'auto' or 'gymnasium'")
    if not numba_installed():
        raise ConfigError("fitness.backend", "'native' needs numba: pip install "
                                             "\"dtcc[native]\" (or use 'auto' or 'gymnasium')")
    return "native"


def make_evaluator(task: TaskSpec, qparams: QParams | None = None, n_episodes: int = 10,
                   early_stopping: EarlyStopping | None = None,
                   features: Features | None = None, backend: str = "auto"
                   ) -> EpisodeEvaluator:
    """An evaluator of the chosen backend (see ``resolve_backend``)."""
    if resolve_backend(backend, task, features) == "gymnasium":
        return Evaluator(task, qparams, n_episodes, early_stopping, features)
    from dtcc.rl.native.evaluator import NativeEvaluator  # imports numba: only when used

    return NativeEvaluator(task, qparams, n_episodes, early_stopping, features)


def warm_up(backend: str, task: TaskSpec, features: Features | None) -> float:
    """Compile the native kernels now if the run uses them; seconds spent (0 if not)."""
    if resolve_backend(backend, task, features) != "native":
        return 0.0
    from dtcc.rl.native.evaluator import warm_up as compile_kernels

    return compile_kernels()


def train(tree: Tree, task: TaskSpec, qparams: QParams, n_episodes: int,
          seeds: Seed, early_stopping: EarlyStopping | None = None,
          *, features: Features | None = None, table: ActionTable | None = None,
          backend: str = "auto") -> TrainResult:
    """Train a tree's leaves by Q-learning for ``n_episodes`` (Algorithm 3).

    Args:
        tree: The tree; ``Learned`` leaves learn, ``Action(k)`` leaves always take ``k``.
        task: A discrete-action task, or a continuous one with ``table``.
        qparams: Q-learning hyperparameters.
        n_episodes: Training episodes (n_e), fewer if early stopping triggers.
        seeds: Root seed: the training episodes' reset seeds and the Q-learning Generator
            (initial values, ε decisions) both derive from it.
        early_stopping: Optional stopping rule (thesis LunarLander setup).
        features: Optional feature stage applied to every observation before the tree.
        table: The action table of a continuous task (leaves learn which row to send).
        backend: ``auto``, ``native`` or ``gymnasium`` (same numbers, different speed).
    """
    evaluator = make_evaluator(task, qparams, n_episodes, early_stopping, features, backend)
    try:
        return evaluator.train(tree, seeds, table)
    finally:
        evaluator.close()


def evaluate_greedy(tree: Tree, leaf_actions: Mapping[int, int] | None, task: TaskSpec,
                    episodes: int, seed: Seed,
                    noise_sigma: float = 0.0, *, features: Features | None = None,
                    table: ActionTable | None = None, backend: str = "auto") -> TestResult:
    """Test a tree greedily, learning off, on episodes disjoint from any training episode.

    Args:
        tree: The tree; ``Learned`` leaves take ``leaf_actions[id]``.
        leaf_actions: Greedy action per learned leaf id (``TrainResult.leaf_actions()``).
        task: A discrete-action task.
        episodes: Number of test episodes (the thesis uses 100).
        seed: Root seed; test reset seeds come from a stream disjoint from training's.
        noise_sigma: Standard deviation of Gaussian noise added to every raw observation
            component before the feature stage (robustness tests); 0 for none.
        features: Optional feature stage, as in training.
        table: The action table of a continuous task; ``Slot(k)`` leaves send row ``k``.
        backend: ``auto``, ``native`` or ``gymnasium`` (same numbers, different speed).
    """
    evaluator = make_evaluator(task, None, 1, None, features, backend)
    try:
        return evaluator.evaluate(tree, leaf_actions, episodes, seed, noise_sigma, table)
    finally:
        evaluator.close()
