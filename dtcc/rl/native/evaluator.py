"""The native backend's Evaluator: the gymnasium ``Evaluator``'s answers, at kernel speed.

It takes the same arguments and returns the same ``TrainResult``/``TestResult`` as
``dtcc.rl.fitness.Evaluator``, computed by the numba kernels: the seeds, the Q-table's
initial values and the ε-greedy stream come from the very same ``SeedSequence`` branches
(the Q Generator's PCG64 state is handed to the kernel after the initial values are drawn),
so for one seed both backends agree number for number. Early stopping runs the kernel in
ranges of Δ_e episodes and asks the same ``EarlyStopping.should_stop`` in between. Noisy
test episodes (``noise_sigma > 0``) draw Gaussian noise from numpy, so they go to the
gymnasium evaluator, built on first use.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any, Final

import numpy as np

from dtcc.errors import DtccError
from dtcc.ir.leaves import resolve_leaves
from dtcc.ir.nodes import Leaf, Learned, Tree
from dtcc.ir.program import Features
from dtcc.ir.walk import leaves
from dtcc.rl.episodes import BRANCHES, Seed
from dtcc.rl.evaluator import EvaluatorBase
from dtcc.rl.fitness import (
    ActionTable,
    EarlyStopping,
    Evaluator,
    TestResult,
    TrainResult,
    fixed_actions,
    summarise_test,
)
from dtcc.rl.native.envs import first_observations, push_cost, reset_states
from dtcc.rl.native.flat import FlatGenome
from dtcc.rl.native.kernel import greedy_episodes, train_episodes
from dtcc.rl.native.lower import lower
from dtcc.rl.native.rng import branch_entropies, branch_entropy, episode_stream
from dtcc.rl.native.tasks import ACROBOT, ENV_CODES, N_OBS, native_code
from dtcc.rl.qlearning import QParams
from dtcc.tasks import TaskSpec, get_task, program_inputs

__all__ = ["NativeEvaluator", "warm_up"]

_CACHE_SIZE: Final = 4096
_TRAIN_Q: Final = (BRANCHES["train"], BRANCHES["q"])
_Array = np.ndarray[Any, Any]


class NativeEvaluator(EvaluatorBase):
    """Trains and tests trees with the numba kernels; same interface as ``Evaluator``."""

    def __init__(self, task: TaskSpec, qparams: QParams | None = None, n_episodes: int = 10,
                 early_stopping: EarlyStopping | None = None,
                 features: Features | None = None) -> None:
        """Check the task has a native form and prepare the feature stage's arrays.

        Raises:
            DtccError: The task (or its feature stage) has no native implementation.
        """
        code = native_code(task, features)
        if code is None:
            raise DtccError(f"task {task.id}", "has no native implementation; native tasks: "
                            f"{', '.join(ENV_CODES)} with features identity or minmax")
        super().__init__(task, qparams, n_episodes, early_stopping, features)
        self.env_code = code
        self.max_steps = int(task.max_episode_steps or 0)
        self._scaling = self._scaling_arrays(features)
        self._params = self._parameters()
        self._trees: OrderedDict[int, tuple[Tree, tuple[_Array, ...],
                                            dict[tuple[int, int], _Array],
                                            tuple[Leaf, ...]]] = OrderedDict()
        self._gymnasium: Evaluator | None = None
        self._discrete = (task.n_actions, np.zeros(0), np.zeros(0))  # read-only in the kernels
        self._no_obs = np.zeros((0, N_OBS[code]))

    def _scaling_arrays(self, features: Features | None) -> tuple[_Array, _Array]:
        """The min-max stage's lows and spans (as ``dtcc.ir.features``), empty for identity."""
        if features is None or features.kind == "identity":
            return np.zeros(0), np.zeros(0)
        inputs = program_inputs(self.task, features)
        low = np.array([s.low for s in inputs], dtype=np.float64)
        span = np.array([s.high - s.low for s in inputs], dtype=np.float64)
        return low, span

    def close(self) -> None:
        """Release the gymnasium evaluator of noisy tests, if one was built."""
        if self._gymnasium is not None:
            self._gymnasium.close()

    def _flat(self, tree: Tree, n_actions: int, learned: int) -> tuple[_Array, ...]:
        """The lowered tree and its leaves' fixed actions as the kernels' arguments.

        Cached by identity, not by value: hashing a large frozen tree costs more than its
        evaluation, and a worker's parse cache hands out the same object for the same
        phenotype. The entry holds the tree, so its id cannot be reused while cached.
        """
        entry = self._trees.get(id(tree))
        if entry is None or entry[0] is not tree:
            low = lower(tree)
            entry = self._trees[id(tree)] = (tree, (
                low.nodes, low.values, low.code, low.consts,
                np.array([low.root, low.stack], dtype=np.int64)), {}, low.leaves)
            if len(self._trees) > _CACHE_SIZE:
                self._trees.popitem(last=False)
        actions = entry[2].get((n_actions, learned))
        if actions is None:
            actions = entry[2][n_actions, learned] = np.array(
                fixed_actions(tree, n_actions, learned, self._slots, entry[3]), dtype=np.int64)
        return *entry[1], actions

    def _decoding(self, table: ActionTable | None) -> tuple[int, _Array, _Array]:
        """Choices per leaf, and a continuous task's push and action cost per slot.

        Raises:
            DtccError: As ``Evaluator``: a continuous task needs a table, a discrete one none.
        """
        table = self.check_table(table, 1)
        if table is None:
            return self._discrete
        pushes = np.array([float(row[0]) for row in table], dtype=np.float64)
        return len(table), pushes, np.array([push_cost(p) for p in pushes.tolist()])

    def _first_obs(self, entropy: _Array, n: int, top: int) -> _Array:
        """Reset observations the kernel cannot compute itself (Acrobot), else none."""
        if self.env_code != ACROBOT:
            return self._no_obs
        seeds = episode_stream(entropy, n, np.uint64(top))
        return first_observations(self.env_code, reset_states(self.env_code, seeds))

    def _parameters(self) -> tuple[_Array, _Array]:
        """The kernel's integer and float settings (see ``train_episodes``)."""
        p, es = self.qparams, self.early_stopping
        auto = p.learning_rate == "auto"
        ints = [p.decay_per == "step", auto, p.visit_offset, p.always_bootstrap,
                p.ties == "random", es.delta if es is not None else 0]
        floats = [p.epsilon, p.epsilon_decay, p.q_low, p.q_high,
                  0.0 if auto else float(p.learning_rate), p.discount]
        return np.array(ints, dtype=np.int64), np.array(floats, dtype=np.float64)

    def train(self, tree: Tree, seed: Seed,
              table: ActionTable | None = None) -> TrainResult:
        """Run the training episodes with Q-learning on; the gymnasium path's numbers."""
        n_actions, pushes, costs = self._decoding(table)
        *flat, forced = self._flat(tree, n_actions, -1)
        return self._train(tuple(flat), forced, n_actions, pushes, costs, seed)

    def train_flat(self, genome: FlatGenome, seed: Seed,
                   table: ActionTable | None = None) -> TrainResult:
        """``train`` of a genotype mapped straight to arrays (``dtcc.ge.genomap``)."""
        n_actions, pushes, costs = self._decoding(table)
        return self._train(genome.arrays, genome.forced(n_actions, self._slots), n_actions,
                           pushes, costs, seed)

    def _train(self, flat: tuple[_Array, ...], forced: _Array, n_actions: int, pushes: _Array,
               costs: _Array, seed: Seed) -> TrainResult:
        q = np.empty((forced.size, n_actions))
        visits = np.zeros(q.shape, dtype=np.int64)
        returns = np.empty(self.n_episodes)
        train_entropy, q_entropy = branch_entropies(seed, _TRAIN_Q)
        first = self._first_obs(train_entropy, self.n_episodes, 0)
        done, steps, stopped = train_episodes(
            self.env_code, self.max_steps, self.n_episodes, train_entropy,
            q_entropy, first, *flat, *self._scaling,
            q, visits, forced, *self._params, pushes, costs, returns)
        ran = returns[:done].tolist()
        return TrainResult(
            fitness=self.scored(ran), returns=tuple(ran),
            q=tuple(map(tuple, q.tolist())), visits=tuple(map(tuple, visits.tolist())),
            steps=steps,
            stopped_early=stopped)

    def evaluate(self, tree: Tree, leaf_actions: Mapping[int, int] | None, episodes: int,
                 seed: Seed, noise_sigma: float = 0.0,
                 table: ActionTable | None = None) -> TestResult:
        """Greedy test episodes, learning off (noisy ones on the gymnasium path)."""
        self.check_test(episodes, noise_sigma)
        if noise_sigma > 0.0:
            if self._gymnasium is None:
                self._gymnasium = Evaluator(self.task, self.qparams, 1, None, self.features)
            return self._gymnasium.evaluate(tree, leaf_actions, episodes, seed, noise_sigma,
                                            table)
        n_actions, pushes, costs = self._decoding(table)
        resolved = resolve_leaves(tree, leaf_actions, slots=self._slots)
        actions = np.array(fixed_actions(resolved, n_actions, 0, self._slots), dtype=np.int64)
        counts = np.zeros(actions.size, dtype=np.int64)
        entropy = branch_entropy(seed, BRANCHES["test"])
        first = self._first_obs(entropy, episodes, 1 << 63)
        out = np.empty(episodes)
        steps = greedy_episodes(self.env_code, self.max_steps, entropy, first,
                                *self._flat(tree, n_actions, -1)[:-1], *self._scaling, actions,
                                pushes, costs, counts, out)
        visits = {leaf.id: int(counts[leaf.id]) for leaf in leaves(tree)}
        return summarise_test(out.tolist(), steps, self.task.solve_threshold, visits)


def warm_up() -> float:
    """Compile (or load from numba's cache) both kernels now; returns the seconds it took.

    Every task and tree shares the kernels' argument types, so one tiny CartPole training
    and test covers them all. Called in the parent before worker processes fork, so the
    workers inherit compiled code instead of each compiling it.
    """
    started = time.perf_counter()
    tree = Leaf(0, Learned())
    with NativeEvaluator(get_task("CartPole-v1"), QParams(), 1) as evaluator:
        evaluator.train(tree, 0)
        evaluator.evaluate(tree, {0: 0}, 1, 0)
    return time.perf_counter() - started
