"""Q-learning in the leaves of a decision tree (thesis eq. 3.1–3.3).

Each leaf holds one action value per action. The tree maps a state to a leaf, so the leaf
stands in for the state: ``T(s, a) += α [r + γ max_a' T(s', a') − T(s, a)]``. Everything
here is plain Python lists and floats: the tables are tiny (leaves × actions) and are read
and written once per environment step, where numpy's per-call overhead would dominate.

Conventions (the same in the fast episode loop and the reference functions below). The
defaults are the thesis' method (Algorithm 3, eq. 3.1–3.2 and its code); each departure
from it is a named ``QParams`` option:

* One uniform ``u`` is drawn per decision. ``u < ε`` explores with action
  ``floor(u / ε · n_actions)`` — conditional on exploring, ``u / ε`` is again uniform — so
  one draw decides both, and draws come in pre-drawn batches from the episode's Generator.
* Argmax ties (``ties = "random"``, the thesis code's ``np.random.choice`` among the
  maxima): conditional on exploiting, ``(u − ε) / (1 − ε)`` is uniform too and picks the
  tied action, so breaking ties costs no extra draw and the stream stays the seed's alone.
  ``ties = "first"`` gives them to the lowest index.
* Every transition bootstraps (``always_bootstrap``, Algorithm 3 line 13, whose loop has no
  terminal case; the thesis code also updated from the final state). Off, a terminated
  transition's target is its reward alone; a truncated one (time limit) still bootstraps.
* ``learning_rate = "auto"``: α = 1 / (v + ``visit_offset``), v the pair's updates including
  this one. The thesis code's counter starts at 1 and counts the choice before the update,
  so its first update has α = 1/2 and keeps half of Q0 (offset 1); offset 0 is the
  textbook sample average, whose first update overwrites Q0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Literal

import numpy as np

from dtcc.errors import ConfigError
from dtcc.validate import check_choice, check_int, check_number, check_probability

__all__ = ["LeafTables", "QParams", "UniformStream", "epsilon_at", "greedy", "select", "update"]

_BATCH: Final = 1024


@dataclass(frozen=True, slots=True)
class QParams:
    """Hyperparameters of the leaves' Q-learning (thesis Tables 3.4–3.6); validated once."""

    epsilon: float = 0.05
    """ε0, the probability of a uniformly random action (eq. 3.1)."""
    epsilon_decay: float = 1.0
    """ε_k = decay^k · ε0; 1.0 keeps ε fixed (Table 3.6 uses 0.99 with ε0 = 1)."""
    decay_per: Literal["episode", "step"] = "episode"
    """What k counts: training episodes seen, or environment steps ("samples") seen."""
    learning_rate: float | Literal["auto"] = 0.001
    """α, or "auto" for 1/v with v the visits of the (leaf, action) pair including this one."""
    discount: float = 0.9
    """γ, the discount of the bootstrapped next-leaf value (eq. 3.2)."""
    q_low: float = -1.0
    """Lower end of the uniform initialisation of Q (Table 3.4: U(-1, 1))."""
    q_high: float = 1.0
    """Upper end of the initialisation; equal to ``q_low`` for a constant (Table 3.6: 0)."""
    always_bootstrap: bool = True
    """Bootstrap from terminal states too (Algorithm 3, the thesis); false: reward alone."""
    ties: Literal["random", "first"] = "random"
    """Argmax ties: "random" among the maxima (the thesis code) or "first" (lowest index)."""
    visit_offset: int = 1
    """With "auto", α = 1/(v + offset): 1 = the thesis code (first α = 1/2), 0 = textbook 1/v."""

    def __post_init__(self) -> None:
        check_probability("qlearning.epsilon", self.epsilon)
        check_number("qlearning.epsilon_decay", self.epsilon_decay, 0.0, 1.0)
        if self.epsilon_decay == 0.0:
            raise ConfigError("qlearning.epsilon_decay", "must lie in (0, 1], got 0")
        check_choice("qlearning.decay_per", self.decay_per, ("episode", "step"))
        lr = self.learning_rate
        if lr != "auto":
            if isinstance(lr, str):
                raise ConfigError("qlearning.learning_rate",
                                  f"must be 'auto' or a number in (0, 1], got {lr!r}")
            check_number("qlearning.learning_rate", lr, 0.0, 1.0)
            if lr == 0.0:
                raise ConfigError("qlearning.learning_rate",
                                  "must be 'auto' or a number in (0, 1], got 0")
        check_probability("qlearning.discount", self.discount)
        low = check_number("qlearning.q_low", self.q_low)
        if check_number("qlearning.q_high", self.q_high) < low:
            raise ConfigError("qlearning.q_low",
                              f"need q_low <= q_high, got [{self.q_low}, {self.q_high}]")
        if not isinstance(self.always_bootstrap, bool):
            raise ConfigError("qlearning.always_bootstrap",
                              f"must be true or false, got {self.always_bootstrap!r}")
        check_choice("qlearning.ties", self.ties, ("random", "first"))
        check_int("qlearning.visit_offset", self.visit_offset, low=0)


@dataclass(slots=True)
class LeafTables:
    """Per-leaf action values and (leaf, action) visit counts, indexed by leaf id."""

    q: list[list[float]]
    visits: list[list[int]]

    @classmethod
    def create(cls, n_rows: int, n_actions: int, params: QParams,
               rng: np.random.Generator) -> LeafTables:
        """Rows for leaf ids ``0 … n_rows-1``, Q drawn uniformly in ``[q_low, q_high)``."""
        if params.q_low == params.q_high:
            q = [[float(params.q_low)] * n_actions for _ in range(n_rows)]
        else:
            q = rng.uniform(params.q_low, params.q_high, size=(n_rows, n_actions)).tolist()
        return cls(q, [[0] * n_actions for _ in range(n_rows)])


class UniformStream:
    """Uniforms in [0, 1) from a Generator, drawn in batches, consumed strictly in order.

    The fast episode loop reads ``buffer``/``position`` into locals and writes them back,
    so the stream (and every result) depends only on the Generator's seed.
    """

    __slots__ = ("buffer", "position", "rng")

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.buffer: list[float] = []
        self.position = 0

    def refill(self) -> list[float]:
        """A fresh batch (the old one is used up); resets the position."""
        batch: list[float] = self.rng.random(_BATCH).tolist()
        self.buffer, self.position = batch, 0
        return batch

    def next(self) -> float:
        """The next uniform (the reference path; the fast loop inlines this)."""
        if self.position == len(self.buffer):
            self.refill()
        value = self.buffer[self.position]
        self.position += 1
        return value


def epsilon_at(params: QParams, k: int) -> float:
    """ε_k = decay^k · ε0, with k the episodes (or steps) seen so far."""
    return params.epsilon * params.epsilon_decay ** k


def greedy(row: list[float]) -> int:
    """The action with the highest value; ties go to the lowest index."""
    return row.index(max(row))


def select(row: list[float], epsilon: float, u: float,
           ties: Literal["random", "first"] = "random") -> int:
    """ε-greedy choice (eq. 3.1) decided by one uniform ``u`` in [0, 1).

    Exploiting (``u >= ε``), a tie among maxima is broken by ``(u − ε) / (1 − ε)``, again
    uniform in [0, 1), when ``ties`` is "random"; "first" takes the lowest index.
    """
    if u < epsilon:
        return min(int(u / epsilon * len(row)), len(row) - 1)
    top = max(row)
    if ties == "first" or row.count(top) == 1:
        return row.index(top)
    best = [i for i, v in enumerate(row) if v == top]
    return best[min(int((u - epsilon) / (1.0 - epsilon) * len(best)), len(best) - 1)]


def update(tables: LeafTables, leaf: int, action: int, reward: float, next_leaf: int,
           terminated: bool, params: QParams) -> None:
    """One Bellman update of ``Q[leaf][action]`` (eq. 3.2) after observing the next leaf."""
    counts = tables.visits[leaf]
    counts[action] += 1
    if terminated and not params.always_bootstrap:
        target = reward
    else:
        target = reward + params.discount * max(tables.q[next_leaf])
    rate = params.learning_rate
    lr = 1.0 / (counts[action] + params.visit_offset) if rate == "auto" else rate
    row = tables.q[leaf]
    row[action] += lr * (target - row[action])
