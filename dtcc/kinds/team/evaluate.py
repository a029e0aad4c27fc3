"""The Evaluator seam of team runs: a team job → each agent's fitness and learned leaves.

A job is small plain data (each agent's phenotype text, the seed of its episodes, how many);
the worker holds the environment and a phenotype → tree cache, built once per process.
Each agent's leaves start fresh, learn over all ``n_e`` episodes (IQL) and come back with
the result, so the run can keep the leaves of the best individuals; an agent's fitness is
the 70th percentile (midpoint) of its per-episode returns (specs/battlefield.md).

Two backends give the same numbers: this module's, which steps PettingZoo's environment,
and ``dtcc.kinds.team.native``'s one numba call per evaluation; ``dtcc.kinds.team.backend``
picks by ``[fitness] backend``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np

from dtcc.ir.nodes import Tree
from dtcc.ir.treecache import TreeCache
from dtcc.kinds.team.episode import EpisodeResult, Member, run_episode
from dtcc.kinds.team.iql import IQLParams, Learner
from dtcc.kinds.team.tree import FlatTree
from dtcc.rl.evaluator import INVALID_FITNESS
from dtcc.tasks.battlefield import MultiAgentTask, get_task

__all__ = ["INVALID", "LeafData", "TeamEvaluator", "TeamJob", "TeamResult",
           "percentile70"]

INVALID: Final = INVALID_FITNESS
"""Fitness of a genotype that maps to no tree (the one value of every episode kind)."""


def percentile70(returns: Sequence[float]) -> float:
    """The 7th decile of returns, interpolated at the midpoint (numpy ``midpoint``)."""
    return float(np.percentile(np.asarray(returns, dtype=np.float64), 70, method="midpoint"))


@dataclass(frozen=True, slots=True)
class TeamJob:
    """One team evaluation: agent ``k`` plays phenotype ``phenotypes[k]`` (None: random)."""

    phenotypes: tuple[str | None, ...]
    seed: np.random.SeedSequence
    episodes: int


@dataclass(frozen=True, slots=True)
class LeafData:
    """One agent's learned leaves: Q-values, visits and ε per leaf id (plain lists)."""

    q: list[list[float]]
    visits: list[list[int]]
    eps: list[float]


@dataclass(frozen=True, slots=True)
class TeamResult:
    """Each agent's fitness and leaves, plus the team's mean kills and the work done."""

    fitness: tuple[float, ...]
    leaves: tuple[LeafData | None, ...]
    kills_mean: float
    agent_steps: int


class TeamEvaluator:
    """Built once per worker: the environment, the task and the tree cache."""

    def __init__(self, task_id: str, max_cycles: int, params: IQLParams) -> None:
        self.task: MultiAgentTask = get_task(task_id, max_cycles)
        self.params = params
        self.env = self.task.make_env()
        self.tree = TreeCache(self.task.signature)
        """The tree of a phenotype (None if too deep), cached."""

    def close(self) -> None:
        """Release the environment."""
        self.env.close()

    def __call__(self, job: TeamJob) -> TeamResult:
        """Train the team's leaves over the job's episodes and score every agent."""
        agents, episode_seeds = job.seed.spawn(2)
        team = [self._member(p, np.random.default_rng(s))
                for p, s in zip(job.phenotypes, agents.spawn(len(job.phenotypes)),
                                strict=True)]
        if all(m.tree is None for m in team):
            return TeamResult(tuple(INVALID for _ in team), tuple(None for _ in team), 0.0, 0)
        results = self.play(team, episode_seeds, job.episodes, learn=True)
        returns = np.array([r.returns for r in results])
        fitness = tuple(percentile70(returns[:, k].tolist()) if m.tree is not None else INVALID
                        for k, m in enumerate(team))
        leaves = tuple(None if m.learner is None else
                       LeafData(m.learner.q, m.learner.visits, m.learner.eps) for m in team)
        return TeamResult(fitness, leaves, float(np.mean([r.kills for r in results])),
                          sum(r.agent_steps for r in results))

    def play(self, team: Sequence[Member], seeds: np.random.SeedSequence, episodes: int,
             learn: bool) -> list[EpisodeResult]:
        """``episodes`` episodes, episode ``e`` seeded by child ``e`` of ``seeds``."""
        out = []
        for child in seeds.spawn(episodes):
            rng = np.random.default_rng(child)
            out.append(run_episode(self.env, self.task, team, int(rng.integers(2**31)), rng,
                                   learn))
        return out

    def member(self, tree: Tree, learner: Learner) -> Member:
        """A team member of this backend playing ``tree`` with ``learner``'s leaves."""
        return Member(FlatTree(tree), learner)

    def _member(self, text: str | None, rng: np.random.Generator) -> Member:
        tree = None if text is None else self.tree(text)
        if tree is None:
            return Member(None, None)
        n_leaves = FlatTree(tree).n_leaves
        return self.member(tree, Learner.create(n_leaves, self.task.n_actions, self.params,
                                                rng))
