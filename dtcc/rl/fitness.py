"""Fitness of a tree (thesis Algorithm 3) and greedy testing of a trained tree.

``Evaluator`` is what a worker process holds: it builds the task's environment once and
reuses it for every tree it is handed, so a generation costs environment *steps*, not
environment constructions. It is the gymnasium backend and the reference the native one
(``dtcc.rl.native``) must match; ``dtcc.rl.backend`` chooses between them.

Continuous tasks (thesis chapter 4) use the same Q-learning over *slots*: each call gets an
action table (one row of ``s_a`` numbers per slot), the leaves learn which slot to pick, and
the environment receives ``table[slot]``. The episode loops never know the difference: they
hand an integer to a step function that looks the row up.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from dtcc.errors import DtccError
from dtcc.ir.leaves import resolve_leaves
from dtcc.ir.nodes import Action, Leaf, Learned, Slot, Tree
from dtcc.ir.program import Features
from dtcc.ir.walk import leaves
from dtcc.rl.closure import compile_tree
from dtcc.rl.episodes import (
    Seed,
    SplitSeed,
    TreeFn,
    episode_seeds,
    generator,
    greedy_episode,
    learning_episode,
    seed_sequence,
)
from dtcc.rl.evaluator import INVALID_FITNESS, ActionTable, EvaluatorBase
from dtcc.rl.qlearning import LeafTables, QParams, UniformStream, epsilon_at, greedy
from dtcc.tasks import TaskSpec, feature_stage
from dtcc.validate import check_choice, check_int

__all__ = ["INVALID_FITNESS", "ActionTable", "EarlyStopping", "Evaluator", "TestResult",
           "TrainResult", "fixed_actions", "resolve_leaves", "summarise_test"]



@dataclass(frozen=True, slots=True)
class EarlyStopping:
    """Stop training once learning stalls (thesis 3.2, LunarLander: Δ_e = 30).

    After every Δ_e episodes except the first Δ_e, the mean return of the last Δ_e episodes
    is compared with the mean of the Δ_e before them; if it is lower, training stops. The
    fitness is then the mean of all episodes run, as Algorithm 3 returns ``mean(scores)``;
    ``score = "window"`` scores the last window only (the thesis' LunarLander code did).
    """

    delta: int = 30
    """Δ_e, the window in episodes."""
    score: Literal["all", "window"] = "all"
    """Fitness when stopping is on: mean of all episodes (Algorithm 3) or of the last window."""

    def __post_init__(self) -> None:
        check_int("early_stopping.delta", self.delta, low=1)
        check_choice("early_stopping.score", self.score, ("all", "window"))

    def should_stop(self, returns: Sequence[float]) -> bool:
        """Whether training stops after these returns (checked at 2Δ, 3Δ, … episodes)."""
        n, d = len(returns), self.delta
        if n < 2 * d or n % d:
            return False
        return statistics.fmean(returns[n - d:]) < statistics.fmean(returns[n - 2 * d:n - d])


@dataclass(frozen=True, slots=True)
class TrainResult:
    """What training a tree produced: its fitness and the learned leaf tables."""

    fitness: float
    """The fitness: mean training return (the last window's with ``score = "window"``)."""
    returns: tuple[float, ...]
    """Return of every training episode, learning on, in order."""
    q: tuple[tuple[float, ...], ...]
    """Learned action values, one row per leaf id."""
    visits: tuple[tuple[int, ...], ...]
    """Updates per (leaf id, action)."""
    steps: int
    """Environment steps used."""
    stopped_early: bool
    """Whether early stopping ended training before ``n_episodes``."""

    def leaf_actions(self) -> dict[int, int]:
        """The greedy action of each leaf id (ties to the lowest index)."""
        return {leaf: greedy(list(row)) for leaf, row in enumerate(self.q)}


@dataclass(frozen=True, slots=True)
class TestResult:
    """Greedy test episodes, learning off."""

    __test__ = False  # not a pytest test class

    returns: tuple[float, ...]
    """Return of every test episode."""
    mean: float
    std: float
    """Population standard deviation of the returns."""
    min: float
    max: float
    solved_share: float
    """Share of episodes whose return reached the task's solve threshold."""
    solved: bool
    """Mean return ≥ the solve threshold (the thesis' resolution criterion)."""
    leaf_visits: dict[int, int]
    """Steps on which each leaf id fired (coverage)."""
    steps: int


def fixed_actions(tree: Tree, n_actions: int, learned: int, slots: bool = False,
                  found: Sequence[Leaf] | None = None) -> list[int]:
    """Per leaf id: a fixed leaf's action (or slot), ``learned`` for a ``Learned`` one.

    ``found``, the tree's leaves when the caller has walked it already, saves a walk.

    Raises:
        DtccError: A fixed leaf names an action (or slot) the task does not have.
    """
    if found is None:
        found = leaves(tree)
    rows = [learned] * (max(leaf.id for leaf in found) + 1)
    for leaf in found:
        match leaf.output:
            case Learned():
                pass
            case Action(k=k) if k < n_actions and not slots:
                rows[leaf.id] = k
            case Slot(k=k) if k < n_actions and slots:
                rows[leaf.id] = k
            case other:
                kind = "slot" if slots else "discrete action"
                raise DtccError("leaves", f"leaf {leaf.id}: {other} is not a {kind} "
                                          f"below {n_actions}")
    return rows


class Evaluator(EvaluatorBase):
    """Trains and tests trees on one task, reusing one environment for all of them.

    A worker process builds one ``Evaluator`` and calls ``fitness`` for every individual it
    receives; results depend only on the tree and the seed, never on what ran before.
    """

    def __init__(self, task: TaskSpec, qparams: QParams | None = None, n_episodes: int = 10,
                 early_stopping: EarlyStopping | None = None,
                 features: Features | None = None) -> None:
        """Build the environment and the feature stage (the checks: ``EvaluatorBase``)."""
        super().__init__(task, qparams, n_episodes, early_stopping, features)
        self.env = task.make()
        self._stage = feature_stage(task, features)
        self._identity = features is None or features.kind == "identity"

    def _decoding(self, table: ActionTable | None) -> tuple[int, Callable[[int], Any]]:
        """The number of choices a leaf has, and the step function taking that choice.

        Raises:
            DtccError: A continuous task without an action table (or with rows of the wrong
                width), or a discrete task given one.
        """
        table = self.check_table(table, self.task.n_actions)
        if table is None:
            return self.task.n_actions, self.env.step
        rows = [np.array(row, dtype=np.float64) for row in table]
        env_step = self.env.step
        return len(rows), lambda slot: env_step(rows[slot])

    def close(self) -> None:
        """Release the environment."""
        self.env.close()

    def _tree_fn(self, tree: Tree) -> TreeFn:
        policy = compile_tree(tree, self.task.n_inputs)
        if self._identity:
            return policy
        stage = self._stage
        return lambda obs: policy(stage(obs))

    def train(self, tree: Tree, seed: Seed,
              table: ActionTable | None = None) -> TrainResult:
        """Run the training episodes with Q-learning on; see ``train``."""
        params, es = self.qparams, self.early_stopping
        n_actions, step = self._decoding(table)
        fn = self._tree_fn(tree)
        forced = fixed_actions(tree, n_actions, -1, self._slots)
        if not isinstance(seed, SplitSeed):
            seed = seed_sequence(seed)  # built once: both streams branch from it
        rng = generator(seed, "q")
        tables = LeafTables.create(len(forced), n_actions, params, rng)
        uniforms = UniformStream(rng)
        reset = self.env.reset
        returns: list[float] = []
        steps, epsilon, stopped = 0, params.epsilon, False
        for k, env_seed in enumerate(episode_seeds(seed, self.n_episodes, "train")):
            obs, _ = reset(seed=env_seed)
            if params.decay_per == "episode":
                epsilon = epsilon_at(params, k)
            ret, used, epsilon = learning_episode(step, obs, fn, tables, forced, epsilon,
                                                  params, uniforms)
            returns.append(ret)
            steps += used
            if es is not None and es.should_stop(returns):
                stopped = True
                break
        return TrainResult(
            fitness=self.scored(returns), returns=tuple(returns),
            q=tuple(tuple(float(v) for v in row) for row in tables.q),
            visits=tuple(tuple(row) for row in tables.visits), steps=steps,
            stopped_early=stopped,
        )

    def evaluate(self, tree: Tree, leaf_actions: Mapping[int, int] | None, episodes: int,
                 seed: Seed, noise_sigma: float = 0.0,
                 table: ActionTable | None = None) -> TestResult:
        """Greedy test episodes; see ``evaluate_greedy``."""
        self.check_test(episodes, noise_sigma)
        n_actions, step = self._decoding(table)
        resolved = resolve_leaves(tree, leaf_actions, slots=self._slots)
        actions = fixed_actions(resolved, n_actions, 0, self._slots)
        fn = self._tree_fn(tree)
        counts = [0] * len(actions)
        noise = None
        if noise_sigma > 0.0:
            rng = generator(seed, "noise")
            noise = lambda obs: obs + rng.normal(0.0, noise_sigma, obs.shape)  # noqa: E731
        reset = self.env.reset
        returns, steps = [], 0
        for env_seed in episode_seeds(seed, episodes, "test"):
            obs, _ = reset(seed=env_seed)
            ret, used = greedy_episode(step, obs, fn, actions, counts, noise)
            returns.append(ret)
            steps += used
        return summarise_test(returns, steps, self.task.solve_threshold,
                            {leaf.id: counts[leaf.id] for leaf in leaves(tree)})


def summarise_test(returns: list[float], steps: int, threshold: float,
                visits: dict[int, int]) -> TestResult:
    """The summary of greedy test episodes (every backend reports through this one)."""
    mean = statistics.fmean(returns)
    return TestResult(
        returns=tuple(returns), mean=mean, std=statistics.pstdev(returns),
        min=min(returns), max=max(returns),
        solved_share=sum(r >= threshold for r in returns) / len(returns),
        solved=bool(mean >= threshold), leaf_visits=visits, steps=steps,
    )
