"""Episode loops and episode seeds: the innermost code of the whole search.

Both loops read everything they need into locals before the first step, convert each
observation to a tuple of Python floats once (``tuple(obs.tolist())``), pass actions as
Python ints, and touch no numpy per step. Their arithmetic is exactly that of
``dtcc.rl.qlearning.select``/``update`` (a test replays one against the other).

Seeds: a root ``SeedSequence`` has fixed child branches for training episodes, test
episodes, the Q-learning Generator and the input-noise Generator. Episode seeds are 64-bit:
training seeds have the top bit clear and test seeds have it set, so the two sets are
disjoint by construction, whatever the root seed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Final, Literal

import numpy as np

from dtcc.rl.qlearning import LeafTables, QParams, UniformStream

__all__ = ["BRANCHES", "EnvStep", "Seed", "SeedKey", "SplitSeed", "branch_root",
           "episode_seeds", "generator", "greedy_episode", "learning_episode", "root_fields",
           "seed_sequence"]

EnvStep = Callable[[int], tuple[Any, Any, Any, Any, Any]]
TreeFn = Callable[[tuple[float, ...]], int]
BRANCHES: Final = {"train": 0, "test": 1, "q": 2, "noise": 3}
_TOP_BIT: Final = 1 << 63


@dataclass(frozen=True, slots=True)
class SeedKey:
    """``SeedSequence(entropy, spawn_key=spawn_key)``, named but not built.

    numpy mixes a sequence's pool when it is made (about 10 µs), and an individual's root
    sequence is only ever read for these two fields: every branch below is derived from
    them. So the search names each individual's seed this way, which costs a tenth of that.
    """

    entropy: int
    spawn_key: tuple[int, ...]

    def sequence(self) -> np.random.SeedSequence:
        """The ``SeedSequence`` this key names."""
        return np.random.SeedSequence(self.entropy, spawn_key=self.spawn_key)


@dataclass(frozen=True, slots=True)
class SplitSeed:
    """An evaluation whose episodes and Q-learning streams descend from different roots.

    ``[fitness] episode_seeds`` and ``exploration_seeds`` (thesis code: every evaluation
    resets its episode *i* with the same seed, and re-seeds the Q-learning's random draws
    with the run seed) fix one of the two and leave the other per evaluation: the train and
    test branches come from ``episodes``, the Q-learning and noise branches from
    ``learning``.
    """

    episodes: SeedKey
    """Root of the training (and test) episodes' reset seeds."""
    learning: SeedKey
    """Root of the Q-learning Generator (initial values, ε decisions) and input noise."""


Seed = int | np.random.SeedSequence | SeedKey | SplitSeed
"""A root seed: an int, a sequence spawned by the search, a ``SeedKey``, or a ``SplitSeed``."""

_LEARNING_BRANCHES: Final = frozenset((BRANCHES["q"], BRANCHES["noise"]))


def branch_root(seed: Seed, branch: int) -> int | np.random.SeedSequence | SeedKey:
    """The root a branch (a ``BRANCHES`` number) descends from: ``seed`` unless it is split."""
    if isinstance(seed, SplitSeed):
        return seed.learning if branch in _LEARNING_BRANCHES else seed.episodes
    return seed


def seed_sequence(seed: Seed) -> np.random.SeedSequence:
    """The root sequence of a seed (of a split one: its episodes' root)."""
    if isinstance(seed, SplitSeed):
        seed = seed.episodes
    if isinstance(seed, SeedKey):
        return seed.sequence()
    return seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)


def root_fields(seed: Seed) -> tuple[Any, tuple[int, ...]]:
    """A seed's entropy and spawn key, read without building a ``SeedSequence``.

    A ``SplitSeed`` has two: ask for a branch's with ``branch_root`` first.
    """
    if isinstance(seed, SplitSeed):
        raise TypeError("a SplitSeed has one root per branch; use branch_root")
    if isinstance(seed, (SeedKey, np.random.SeedSequence)):
        return seed.entropy, tuple(seed.spawn_key)
    return int(seed), ()


def _branch(seed: Seed, name: str) -> np.random.SeedSequence:
    # Built from entropy + spawn key rather than .spawn(), which would mutate the parent.
    number = BRANCHES[name]
    entropy, spawn_key = root_fields(branch_root(seed, number))
    return np.random.SeedSequence(entropy, spawn_key=(*spawn_key, number))


def episode_seeds(seed: Seed, n: int,
                  stream: Literal["train", "test"]) -> list[int]:
    """``n`` environment reset seeds of one stream; train and test never share a seed."""
    words = _branch(seed, stream).generate_state(n, dtype=np.uint64).tolist()
    top = 0 if stream == "train" else _TOP_BIT
    return [(w >> 1) | top for w in words]


def generator(seed: Seed, stream: Literal["q", "noise"]
              ) -> np.random.Generator:
    """The Generator of the Q-learning (initial values, ε decisions) or of input noise."""
    return np.random.Generator(np.random.PCG64(_branch(seed, stream)))


def learning_episode(step: EnvStep, first_obs: Any, tree: TreeFn, tables: LeafTables,
                     forced: list[int], epsilon: float, params: QParams,
                     uniforms: UniformStream) -> tuple[float, int, float]:
    """Run one ε-greedy episode with Q-learning on; returns (return, steps, final ε).

    ``forced[leaf]`` is a fixed action for ``Action(k)`` leaves and -1 for learned ones.
    The body inlines ``select``, ``update`` and ``UniformStream.next`` on purpose: this
    loop is dtcc's whole per-step cost (see ``benchmarks/evaluation.py``), so it is one
    function of locals rather than several small ones.
    """
    q, visits, gamma = tables.q, tables.visits, params.discount
    auto = params.learning_rate == "auto"
    alpha = 0.0 if auto else float(params.learning_rate)
    offset = params.visit_offset
    stop_bootstrap = not params.always_bootstrap
    random_ties = params.ties == "random"
    decay = params.epsilon_decay if params.decay_per == "step" else 1.0
    n_actions = len(q[0])
    buffer, position, size = uniforms.buffer, uniforms.position, len(uniforms.buffer)
    leaf = tree(tuple(first_obs.tolist()))
    total, steps = 0.0, 0
    while True:  # one environment step per iteration; every name is a local
        row = q[leaf]
        if position == size:
            buffer, position, size = uniforms.refill(), 0, len(uniforms.buffer)
        u = buffer[position]
        position += 1
        action = forced[leaf]
        if action < 0:
            if u < epsilon:
                action = min(int(u / epsilon * n_actions), n_actions - 1)
            else:
                top = max(row)
                action = row.index(top)
                if random_ties and row.count(top) > 1:
                    best = [i for i, v in enumerate(row) if v == top]
                    pick = int((u - epsilon) / (1.0 - epsilon) * len(best))
                    action = best[min(pick, len(best) - 1)]
        obs, reward, terminated, truncated, _ = step(action)
        total += reward
        steps += 1
        nxt = tree(tuple(obs.tolist()))
        counts = visits[leaf]
        n = counts[action] = counts[action] + 1
        if terminated and stop_bootstrap:
            target = reward
        else:
            target = reward + gamma * max(q[nxt])
        row[action] += (1.0 / (n + offset) if auto else alpha) * (target - row[action])
        epsilon *= decay
        if terminated or truncated:
            break
        leaf = nxt
    uniforms.buffer, uniforms.position = buffer, position
    return float(total), steps, epsilon


def greedy_episode(step: EnvStep, first_obs: Any, tree: TreeFn, actions: list[int],
                   leaf_counts: list[int], noise: Callable[[Any], Any] | None = None
                   ) -> tuple[float, int]:
    """Run one episode with fixed leaf actions, counting leaf visits; (return, steps).

    ``noise``, if given, perturbs each raw observation (a numpy array) before the tree.
    """
    obs = first_obs if noise is None else noise(first_obs)
    total, steps = 0.0, 0
    while True:
        leaf = tree(tuple(obs.tolist()))
        leaf_counts[leaf] += 1
        obs, reward, terminated, truncated, _ = step(actions[leaf])
        total += reward
        steps += 1
        if terminated or truncated:
            return float(total), steps
        if noise is not None:
            obs = noise(obs)
