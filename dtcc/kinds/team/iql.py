"""Independent Q-learning in one agent's leaves (thesis chapter 6, Table 6.3).

Each agent learns alone: its leaves hold one value per action, initialised uniformly in
``[q_low, q_high]``; the learning rate of a (leaf, action) pair is ``1/v``, ``v`` its updates
so far including this one; the discount is 0.9. Exploration is per leaf, as in the
authors' code: a leaf's ε starts at ``epsilon`` and is multiplied by ``epsilon_decay`` at
every visit of that leaf, floored at ``epsilon_min``, and persists over all the episodes
of an evaluation. Plain lists: a table is tiny and touched once per agent per step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dtcc.errors import ConfigError
from dtcc.validate import check_number, check_probability

__all__ = ["IQLParams", "Learner"]


@dataclass(frozen=True, slots=True)
class IQLParams:
    """The ``[iql]`` table; defaults are the thesis'."""

    q_low: float = -1.0
    """Lower end of the uniform initialisation of every Q-value."""
    q_high: float = 1.0
    """Upper end of the initialisation."""
    discount: float = 0.9
    """γ of the bootstrapped next-leaf value."""
    epsilon: float = 1.0
    """ε0 of every leaf."""
    epsilon_decay: float = 0.99
    """Factor applied to a leaf's ε at each of its visits."""
    epsilon_min: float = 0.05
    """Floor of a leaf's ε."""

    def __post_init__(self) -> None:
        if check_number("iql.q_high", self.q_high) < check_number("iql.q_low", self.q_low):
            raise ConfigError("iql.q_low", f"need q_low <= q_high, got [{self.q_low}, "
                              f"{self.q_high}]")
        check_probability("iql.discount", self.discount)
        check_probability("iql.epsilon", self.epsilon)
        check_number("iql.epsilon_decay", self.epsilon_decay, 0.0, 1.0)
        check_probability("iql.epsilon_min", self.epsilon_min)


class Learner:
    """One agent's leaf tables: Q-values, visit counts and each leaf's current ε."""

    __slots__ = ("decay", "discount", "eps", "floor", "q", "visits")

    def __init__(self, q: list[list[float]], visits: list[list[int]], eps: list[float],
                 params: IQLParams) -> None:
        self.q, self.visits, self.eps = q, visits, eps
        self.decay, self.floor, self.discount = (params.epsilon_decay, params.epsilon_min,
                                                 params.discount)

    @classmethod
    def create(cls, n_leaves: int, n_actions: int, params: IQLParams,
               rng: np.random.Generator) -> Learner:
        """Fresh tables for leaf ids ``0 … n_leaves-1``."""
        q = rng.uniform(params.q_low, params.q_high, size=(n_leaves, n_actions)).tolist()
        return cls(q, [[0] * n_actions for _ in range(n_leaves)],
                   [params.epsilon] * n_leaves, params)

    def choose(self, leaf: int, u: float, random_action: int) -> int:
        """ε-greedy at ``leaf`` (``u`` uniform in [0, 1)), then decay that leaf's ε."""
        eps = self.eps[leaf]
        self.eps[leaf] = max(eps * self.decay, self.floor)
        if u < eps:
            return random_action
        return self.greedy(leaf)

    def greedy(self, leaf: int) -> int:
        """The leaf's best action; ties go to the lowest index."""
        row = self.q[leaf]
        return row.index(max(row))

    def tally(self, counts: list[int]) -> None:
        """Greedy decisions per leaf made for this learner elsewhere (a native kernel).

        A plain learner keeps no count; one that counts its ``greedy`` calls adds these.
        """

    def update(self, leaf: int, action: int, reward: float, next_leaf: int | None) -> None:
        """``Q += (r + γ max Q(next) − Q) / v``; no next leaf (the agent died): reward alone."""
        counts = self.visits[leaf]
        counts[action] += 1
        target = reward if next_leaf is None else reward + self.discount * max(self.q[next_leaf])
        row = self.q[leaf]
        row[action] += (target - row[action]) / counts[action]
