"""Post-hoc test of a team (thesis Tables 6.5–6.6): greedy leaves, unseen episodes.

Every agent takes its leaves' recorded actions (learning off), the opponents act at
random, and the figures are Table 6.5's: team kills per episode and the agents' mean
return per episode (mean, std, best, worst) and the share of episodes in which the whole
opposing team died. The random baseline plays the same seeds with a random team. Both run
on either backend (``auto``: the native engine where it plays the task), with the same
figures. Test episodes descend from ``SeedSequence(seed, spawn_key=(2,))``, disjoint from
training.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from dtcc.ir.nodes import Action
from dtcc.ir.walk import leaves as walk_leaves
from dtcc.kinds.team.backend import factory
from dtcc.kinds.team.episode import EpisodeResult, Member
from dtcc.kinds.team.evaluate import TeamEvaluator
from dtcc.kinds.team.files import KEYS
from dtcc.kinds.team.iql import IQLParams, Learner
from dtcc.kinds.team.team import Team
from dtcc.kinds.team.tree import FlatTree
from dtcc.run.seeds import sequence

__all__ = ["KEYS", "summarise", "test_random", "test_team", "with_coverage"]



class Counting(Learner):
    """Fixed leaves (their recorded actions) that count their greedy visits.

    Its Q-values are one-hot rows of those actions, so a backend that reads the tables
    (the native kernel) takes the same actions and reports its counts through ``tally``.
    """

    def __init__(self, actions: list[int], n_actions: int) -> None:
        q = [[float(a == k) for a in range(n_actions)] for k in actions]
        super().__init__(q, [[0] * n_actions for _ in actions], [0.0] * len(actions),
                         IQLParams())
        self.actions = actions
        self.counts = [0] * len(actions)

    def greedy(self, leaf: int) -> int:
        """The recorded action; one more visit of the leaf."""
        self.counts[leaf] += 1
        return self.actions[leaf]

    def tally(self, counts: list[int]) -> None:
        """Visits counted by a native kernel."""
        self.counts = [a + b for a, b in zip(self.counts, counts, strict=True)]


def _members(team: Team, evaluator: TeamEvaluator) -> tuple[list[Member], list[Counting]]:
    members, counters = [], []
    for agent in team.agents:
        flat = FlatTree(agent.tree)
        actions = [0] * flat.n_leaves
        for leaf in walk_leaves(agent.tree):
            fixed = agent.leaves.get(leaf.id)
            actions[leaf.id] = (leaf.output.k if isinstance(leaf.output, Action)
                                else int(fixed.action or 0) if fixed is not None else 0)
        counter = Counting(actions, team.task.n_actions)
        members.append(evaluator.member(agent.tree, counter))
        counters.append(counter)
    return members, counters


def summarise(results: Sequence[EpisodeResult]) -> dict[str, float]:
    """Table 6.5's figures of a list of test episodes."""
    kills = np.array([r.kills for r in results], dtype=np.float64)
    means = np.array([float(np.mean(r.returns)) for r in results])
    return {"kills_mean": float(kills.mean()), "kills_std": float(kills.std()),
            "kills_best": float(kills.max()), "kills_worst": float(kills.min()),
            "return_mean": float(means.mean()), "return_std": float(means.std()),
            "return_best": float(means.max()), "return_worst": float(means.min()),
            "completed_share": float(np.mean([r.completed for r in results])),
            "episodes": float(len(results))}


def _evaluator(team: Team, max_cycles: int | None, backend: str) -> TeamEvaluator:
    cycles = team.task.max_cycles if max_cycles is None else max_cycles
    return factory(team.task.id, cycles, IQLParams(), backend)


def test_team(team: Team, episodes: int = 100, seed: int = 0, max_cycles: int | None = None,
              backend: str = "auto") -> tuple[dict[str, float], list[dict[int, int]]]:
    """The team's Table 6.5 figures and each agent's leaf visit counts over the test.

    ``backend`` is ``[fitness] backend``'s: the same figures on either.
    """
    evaluator = _evaluator(team, max_cycles, backend)
    try:
        members, counters = _members(team, evaluator)
        stream = sequence(seed, "test")
        results = evaluator.play(members, stream, episodes, learn=False)
    finally:
        evaluator.close()
    visits = [dict(enumerate(c.counts)) for c in counters]
    return summarise(results), visits


def test_random(team: Team, episodes: int = 100, seed: int = 0,
                max_cycles: int | None = None, backend: str = "auto") -> dict[str, float]:
    """The same figures for a uniformly random team on the same seeds."""
    evaluator = _evaluator(team, max_cycles, backend)
    try:
        members = [Member(None, None) for _ in team.agents]
        stream = sequence(seed, "test")
        return summarise(evaluator.play(members, stream, episodes, learn=False))
    finally:
        evaluator.close()


def with_coverage(team: Team, visits: list[dict[int, int]]) -> Team:
    """The team with each leaf's share of its agent's test decisions recorded."""
    agents = []
    for agent, counts in zip(team.agents, visits, strict=True):
        total = sum(counts.get(k, 0) for k in agent.leaves) or 1
        agents.append(replace(agent, leaves={k: replace(s, coverage=counts.get(k, 0) / total)
                                             for k, s in agent.leaves.items()}))
    return team.with_agents(tuple(agents))
