"""A hand-written Battlefield team in the thesis' grammar: the yardstick for what search finds.

The rule (attack an adjacent enemy, else step toward the enemies in view, else leave a
crowded minimap bin, else head for the enemies' side of the minimap) is a chain of 17 splits
of Table 6.4's form, so it is a tree GE could produce. Two uses: as a fixed team it tells
how much a tree of this grammar can kill; with its leaves left to IQL it tells whether the
leaves of a good structure are learnable within one evaluation — which separates "the
search does not find the structure" from "the structure's leaves cannot be learned".
"""

from __future__ import annotations

import re

import numpy as np

from dtcc.ir.nodes import Action, Leaf, Learned
from dtcc.ir.parse import parse
from dtcc.ir.walk import leaves
from dtcc.kinds.team.backend import factory
from dtcc.kinds.team.evaluate import LeafData, TeamJob
from dtcc.kinds.team.iql import IQLParams
from dtcc.kinds.team.team import Agent, Team
from dtcc.policy import LeafStats
from dtcc.tasks.battlefield import get_task

__all__ = ["fighting_rule", "fighting_structure", "learned_team", "rule_team"]

_ATTACK = tuple((26 + j, 0.5, 13 + j) for j in range(8))
"""Enemy in neighbour j (Table 6.1's f26-f33) -> attack that neighbour (actions 13-20)."""
_IN_VIEW = ((23, 5), (22, 2), (25, 10), (24, 7))
"""Enemies in view left / above / below / right (f23, f22, f25, f24) -> move 1 that way."""
_GLOBAL = ((18, 5), (17, 2), (21, 10), (20, 7))
"""Enemies' minimap share left / above / below / right (f18, f17, f21, f20) -> move 1."""
_CROWDED = (14, 0.2, 10)
"""A fifth of the other blues in the agent's own minimap bin (f14) -> move 1 below."""
_STAY = 6
"""No action: what an agent does when no rule fires."""


def _chain(rules: list[tuple[int, float, int]]) -> str:
    """``if x[f] < t then <the rest> else action(a)``, one rule after the other."""
    if not rules:
        return f"action({_STAY})"
    (f, t, a), rest = rules[0], rules[1:]
    return f"if x[{f}] < {t} then {_chain(rest)} else action({a})"


def fighting_rule(k: int) -> str:
    """Agent ``k``'s rule with its actions (odd agents look above and below first).

    Both live counts matter to it: one enemy in view out of 12 live is under 0.1, out of
    10 it is not; the own-bin ally share depends on removing the agent itself.
    """
    view = list(_IN_VIEW) if k % 2 == 0 else [_IN_VIEW[i] for i in (1, 2, 0, 3)]
    return _chain([*_ATTACK, *((f, 0.1, a) for f, a in view), _CROWDED,
                   *((f, 0.1, a) for f, a in _GLOBAL)])


def fighting_structure(k: int) -> str:
    """The same tree with every action replaced by a learned leaf."""
    return re.sub(r"action\(\d+\)", "leaf", fighting_rule(k))


def rule_team(max_cycles: int) -> Team:
    """The rule as a team file stores an evolved team: learned leaves, recorded actions."""
    task = get_task("battlefield", max_cycles)
    agents = []
    for k, name in enumerate(task.team):
        fixed = parse(fighting_rule(k), task.signature)
        tree = parse(fighting_structure(k), task.signature)
        table = {}
        for leaf, ruled in zip(leaves(tree), leaves(fixed), strict=True):
            assert isinstance(ruled.output, Action)
            table[leaf.id] = LeafStats(ruled.output.k)
        agents.append(Agent(name, tree, table))
    return Team(task, tuple(agents))


def learned_team(max_cycles: int, episodes: int, seed: int, backend: str = "auto",
                 params: IQLParams | None = None) -> tuple[Team, float]:
    """The structure after one training evaluation (the fitness call's IQL), greedy leaves.

    Returns the team and its mean kills over the training episodes.
    """
    task = get_task("battlefield", max_cycles)
    evaluator = factory(task.id, max_cycles, params or IQLParams(), backend)
    texts = tuple(fighting_structure(k) for k in range(len(task.team)))
    try:
        result = evaluator(TeamJob(texts, np.random.SeedSequence(seed), episodes))
    finally:
        evaluator.close()
    agents = []
    for name, text, data in zip(task.team, texts, result.leaves, strict=True):
        assert data is not None
        tree = parse(text, task.signature)
        agents.append(Agent(name, tree, _greedy_leaves(leaves(tree), data)))
    return Team(task, tuple(agents)), result.kills_mean


def _greedy_leaves(tree_leaves: list[Leaf], data: LeafData) -> dict[int, LeafStats]:
    table = {}
    for leaf in tree_leaves:
        if isinstance(leaf.output, Learned):
            q = data.q[leaf.id]
            table[leaf.id] = LeafStats(q.index(max(q)), tuple(q), tuple(data.visits[leaf.id]))
    return table
