"""One multi-agent episode: the learning team's trees and leaves against a random team.

Per step the live agents' raw observations are stacked and turned into features in one
numpy call (:func:`team_features`), each agent's tree picks a leaf, its learner updates
the previous transition from that leaf and chooses (or, testing, takes the greedy action);
opponents act uniformly at random. An agent without a tree (an unmappable genotype, or the
random baseline) acts at random too.

Randomness: every uniform an episode uses comes from its Generator in a fixed order
(exploration uniforms, random actions of the team, the opponents' actions, each block for
every step up to the time limit), so an episode is a function of its seed alone, whichever
process runs it; :class:`~dtcc.kinds.team.draws.EpisodeDraws` holds them a chunk of steps at
a time, so memory follows the episode, not its time limit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dtcc.kinds.team.draws import EpisodeDraws
from dtcc.kinds.team.iql import Learner
from dtcc.kinds.team.tree import FlatTree
from dtcc.tasks.battlefield import MultiAgentTask
from dtcc.tasks.battlefield_features import battlefield_features

__all__ = ["EpisodeResult", "Member", "run_episode", "team_features"]


@dataclass(slots=True)
class Member:
    """One agent of the learning team: its tree and leaves (both None: random actions)."""

    tree: FlatTree | None
    learner: Learner | None


@dataclass(frozen=True, slots=True)
class EpisodeResult:
    """What an episode gives: each team agent's return, kills, and whether all died."""

    returns: tuple[float, ...]
    kills: int
    completed: bool
    steps: int
    agent_steps: int


def team_features(task: MultiAgentTask, raw: NDArray[Any], allies: int,
                  enemies: int) -> NDArray[np.float64]:
    """The tree inputs of a stack of raw observations (the task's feature stage)."""
    n = len(raw)
    if task.features == "battlefield":
        return battlefield_features(raw, np.full(n, allies), np.full(n, enemies))
    return np.asarray(raw, dtype=np.float64).reshape(n, -1)


Pending = dict[int, tuple[int, int, float]]
"""Per team agent: the leaf it acted from, the action, and the reward that followed."""


def run_episode(env: Any, task: MultiAgentTask, team: Sequence[Member], seed: int,
                rng: np.random.Generator, learn: bool) -> EpisodeResult:
    """Play one episode (reset with ``seed``); learners update when ``learn``.

    A transition is learned when the agent's next leaf is known: at its next step, at the
    episode's end (time limit: bootstrapped from the last observation), or at its death
    (the reward alone: nothing follows).
    """
    draws = EpisodeDraws.of(rng, task)
    explore, wander, foes = _rows(draws)
    obs, _ = env.reset(seed=seed)
    alive, enemies = set(range(len(task.team))), set(task.opponents)
    returns = [0.0] * len(task.team)
    pending: Pending = {}
    kills = steps = agent_steps = 0
    while env.agents and steps <= task.max_cycles:
        if steps == draws.stop:
            draws.advance()
            explore, wander, foes = _rows(draws)
        row = steps - draws.start
        live = [i for i in sorted(alive) if task.team[i] in obs]
        leaves = _leaves(task, team, obs, live, len(alive), len(enemies))
        actions = {task.team[i]: _act(team[i], leaf, pending.pop(i, None), learn,
                                      explore[row][i], wander[row][i])
                   for i, leaf in zip(live, leaves, strict=True)}
        chosen = {i: actions[task.team[i]] for i in live}
        actions.update({name: foes[row][k] for k, name in enumerate(task.opponents)
                        if name in enemies})
        agent_steps += len(actions)
        obs, rewards, terminated, _, _ = env.step(actions)
        for i, leaf in zip(live, leaves, strict=True):
            name = task.team[i]
            reward = float(rewards.get(name, 0.0))
            returns[i] += reward
            if terminated.get(name, False):
                alive.discard(i)
                learner = team[i].learner
                if learn and leaf is not None and learner is not None:
                    learner.update(leaf, chosen[i], reward, None)
            elif leaf is not None:
                pending[i] = (leaf, chosen[i], reward)
        dead = {name for name in enemies if terminated.get(name, False)}
        kills += len(dead)
        enemies -= dead
        steps += 1
    if learn and pending:
        _bootstrap(task, team, obs, pending, len(alive), len(enemies))
    return EpisodeResult(tuple(returns), kills, not enemies, steps, agent_steps)


def _rows(draws: EpisodeDraws) -> tuple[list[Any], list[Any], list[Any]]:
    """The held rows as lists (indexing a list per agent is what the step loop does)."""
    return draws.explore.rows.tolist(), draws.wander.rows.tolist(), draws.foes.rows.tolist()


def _leaves(task: MultiAgentTask, team: Sequence[Member], obs: dict[str, Any],
            live: list[int], allies: int, enemies: int) -> list[int | None]:
    """Each live agent's leaf (None for an agent without a tree)."""
    treed = [i for i in live if team[i].tree is not None]
    found: dict[int, int] = {}
    if treed:
        rows = team_features(task, np.stack([obs[task.team[i]] for i in treed]), allies,
                             enemies).tolist()
        for i, row in zip(treed, rows, strict=True):
            tree = team[i].tree
            assert tree is not None
            found[i] = tree.leaf(row)
    return [found.get(i) for i in live]


def _act(member: Member, leaf: int | None, pending: tuple[int, int, float] | None,
         learn: bool, u: float, random_action: int) -> int:
    learner = member.learner
    if leaf is None or learner is None:
        return random_action
    if not learn:
        return learner.greedy(leaf)
    if pending is not None:
        learner.update(pending[0], pending[1], pending[2], leaf)
    return learner.choose(leaf, u, random_action)


def _bootstrap(task: MultiAgentTask, team: Sequence[Member], obs: dict[str, Any],
               pending: Pending, allies: int, enemies: int) -> None:
    """Learn the last transitions of agents alive at the time limit from the final obs."""
    live = sorted(i for i in pending if task.team[i] in obs)
    for i, leaf in zip(live, _leaves(task, team, obs, live, allies, enemies), strict=True):
        learner = team[i].learner
        if learner is not None and leaf is not None:
            learner.update(*pending[i], leaf)
