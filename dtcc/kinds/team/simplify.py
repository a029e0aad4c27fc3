"""``dtcc simplify`` on a team: every agent's tree through the same passes as a policy.

Per agent: leaves fixed to their recorded actions, then the proven passes (``algebra``,
``deadcode`` within the features' sound [0, 1] bounds, ``merge``), then — unless
``proof_only`` — visit pruning on the team's greedy test episodes and ``merge`` again. The
whole team plays those episodes together (an agent's visits depend on its partners), and
the simplified team is re-tested on the same seeds, so the report shows what changed.
"""

from __future__ import annotations

from dtcc.ir.nodes import Action, Tree
from dtcc.ir.walk import leaves, splits
from dtcc.kinds.team.team import Agent, Team
from dtcc.kinds.team.testing import test_team
from dtcc.metrics import complexity
from dtcc.passes import algebra, deadcode, merge
from dtcc.passes.visits import prune_unvisited
from dtcc.policy import LeafStats
from dtcc.rl import resolve_leaves

__all__ = ["simplify_team"]


def _fixed(agent: Agent, tree: Tree) -> Agent:
    table = {leaf.id: LeafStats(leaf.output.k if isinstance(leaf.output, Action) else None)
             for leaf in leaves(tree)}
    return agent.reshaped(tree, {k: v for k, v in table.items() if v.action is None})


def simplify_team(team: Team, episodes: int, seed: int,
                  proof_only: bool) -> tuple[Team, list[str]]:
    """The simplified team and one report line per agent (and one for the team's test)."""
    bounds = [(s.low, s.high) for s in team.task.inputs]
    before = [a.tree for a in team.agents]
    proven = []
    for agent in team.agents:
        actions = {k: s.action for k, s in agent.leaves.items()}
        proven.append(merge(deadcode(algebra(resolve_leaves(agent.tree, actions)), bounds)))
    draft = team.with_agents(tuple(_fixed(a, t) for a, t in zip(team.agents, proven,
                                                                 strict=True)))
    metrics, visits = test_team(draft, episodes, seed)
    final = proven if proof_only else [merge(prune_unvisited(t, v))
                                       for t, v in zip(proven, visits, strict=True)]
    result = team.with_agents(tuple(_fixed(a, t) for a, t in zip(team.agents, final,
                                                                  strict=True)))
    after, _ = test_team(result, episodes, seed)
    lines = [f"{a.name}: splits {len(splits(b))} -> {len(splits(t))}, leaves "
             f"{len(leaves(b))} -> {len(leaves(t))}, M {complexity(b):.1f} -> "
             f"{complexity(t):.1f} (proven removed {len(splits(b)) - len(splits(p))}, "
             f"unvisited removed {len(splits(p)) - len(splits(t))})"
             for a, b, p, t in zip(team.agents, before, proven, final, strict=True)]
    lines.append(f"team kills on {episodes} test episodes: {metrics['kills_mean']:.2f} before "
                 f"visit pruning, {after['kills_mean']:.2f} after")
    return Team(result.task, result.agents, after, team.provenance), lines
