"""The team artefact, ``*.team.json`` in format ``dtcc.team/1``: every agent, validated.

One document holds the task (environment, agents in order, the 34 inputs with Table 6.1's
words, the 21 action names), one entry per agent (its tree as IR JSON, its learned leaves,
its metrics and provenance), the team's test metrics and the run's provenance. Like
``dtcc.policy/1`` it is user input: the whole document is checked against a schema first
(the field types of ``dtcc.policy_schema``), then for consistency (leaf ids against each
tree, actions in range, the task known), and any failure is one ``PolicyError`` line.
Nothing is evaluated or unpickled.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Final

from dtcc import __version__
from dtcc.artifacts import write_json
from dtcc.emit.deploy import Deployment, Member
from dtcc.errors import DtccError, PolicyError
from dtcc.ir.jsonio import from_json, to_json
from dtcc.ir.leaves import resolve_leaves
from dtcc.ir.limits import check_depth
from dtcc.ir.nodes import Action, Leaf, Learned, Tree
from dtcc.ir.program import Features, Outputs, Program
from dtcc.ir.typecheck import typecheck
from dtcc.ir.walk import leaves
from dtcc.kinds.team.files import TEAM_FORMAT
from dtcc.policy import LeafStats, Policy
from dtcc.policy_schema import (
    Integer,
    LeafTable,
    ListOf,
    Literal,
    Number,
    Object,
    Text,
    TreeData,
    parse,
)
from dtcc.tasks.battlefield import MultiAgentTask, get_task

__all__ = ["FORMAT", "Agent", "Team", "load_team", "loads_team", "resolved_trees", "role",
           "shape_metrics"]

FORMAT: Final = TEAM_FORMAT

_LEAF = Object({"action": Integer(null=True), "q": ListOf(Number()),
                "visits": ListOf(Integer()), "coverage": Number(0.0, 1.0, null=True)})
_INPUT = Object({"name": Text(identifier=True), "label": Text(), "unit": Text(),
                 "low": Number(null=True), "high": Number(null=True)}, required=("name",))
_NUMBERS = Object({key: Number(null=True) for key in (
    "kills_mean", "kills_std", "kills_best", "kills_worst", "return_mean", "return_std",
    "return_best", "return_worst", "completed_share", "episodes", "fitness", "generation",
    "complexity_M", "depth", "splits", "leaves", "seed", "max_cycles")})
_AGENT = Object({"name": Text(), "tree": TreeData(), "leaves": LeafTable(_LEAF),
                 "metrics": _NUMBERS, "phenotype": Text(null=True),
                 "genotype": ListOf(Integer(), null=True)}, required=("name", "tree"))
_TASK = Object({"kind": Literal("pettingzoo"), "id": Text(), "team": ListOf(Text()),
                "opponents": ListOf(Text()), "features": Text(identifier=True),
                "inputs": ListOf(_INPUT, nonempty=True), "actions": ListOf(Text()),
                "max_cycles": Integer(1)}, required=("id", "team", "inputs", "actions"))
_PROVENANCE = Object({key: Text(null=True) for key in (
    "dtcc_version", "grammar", "grammar_sha256", "command", "mode")} | {
    "seed": Integer(null=True), "generations": Integer(null=True)})
DOCUMENT: Final = Object({"format": Literal(FORMAT), "task": _TASK,
                          "agents": ListOf(_AGENT, nonempty=True), "metrics": _NUMBERS,
                          "provenance": _PROVENANCE}, required=("format", "task", "agents"))


@dataclass(frozen=True)
class Agent:
    """One agent of the team: its tree (learned leaves), leaf data, metrics."""

    name: str
    tree: Tree
    leaves: dict[int, LeafStats]
    metrics: dict[str, float] = field(default_factory=dict)
    phenotype: str | None = None
    genotype: tuple[int, ...] | None = None

    def reshaped(self, tree: Tree, table: dict[int, LeafStats]) -> Agent:
        """The agent with another tree (a simplified one), its shape metrics recomputed.

        A rewritten file must never report the old tree's M.
        """
        return replace(self, tree=tree, leaves=table,
                       metrics={**self.metrics, **shape_metrics(tree)})


def shape_metrics(tree: Tree) -> dict[str, float]:
    """The tree's M (thesis eq. 3.1), depth, splits and leaves, as a team file records them."""
    from dtcc.metrics import complexity, depth, splits

    return {"complexity_M": complexity(tree), "depth": float(depth(tree)),
            "splits": float(splits(tree)), "leaves": float(len(leaves(tree)))}


@dataclass(frozen=True)
class Team:
    """A whole team file."""

    task: MultiAgentTask
    agents: tuple[Agent, ...]
    metrics: dict[str, float] = field(default_factory=dict)
    provenance: dict[str, Any] = field(default_factory=dict)

    def policy(self, k: int) -> Policy:
        """Agent ``k`` as a one-agent ``Policy`` (for the passes and the rule sheet)."""
        agent = self.agents[k]
        program = Program(self.task.inputs, agent.tree,
                          Outputs("discrete", tuple(a for a, _ in self.task.actions)),
                          Features("identity"), task_id=self.task.id, task_kind="pettingzoo")
        return Policy(program, dict(agent.leaves), {}, {})

    def deployment(self) -> Deployment:
        """The team as the emitters see it: the task's stage, one tree per agent."""
        m = self.metrics
        rows: list[tuple[str, str]] = []
        if m:
            rows = [("test episodes", str(int(m.get("episodes", 0)))),
                    ("team kills", f"{m.get('kills_mean', 0):.2f} ± {m.get('kills_std', 0):.2f}"),
                    ("agents' mean return",
                     f"{m.get('return_mean', 0):.2f} ± {m.get('return_std', 0):.2f}"),
                    ("completed", f"{100 * m.get('completed_share', 0):.1f} %")]
        members = tuple(Member(agent.name, self.policy(k), role(self, k))
                        for k, agent in enumerate(self.agents))
        return Deployment(title=f"{self.task.id} team of {len(self.agents)} agents",
                          source=f"a {FORMAT} file", stage=self.task.features, params=None,
                          members=members, metric_rows=tuple(rows), team=True,
                          action_words=tuple(words for _, words in self.task.actions))

    def with_agents(self, agents: tuple[Agent, ...]) -> Team:
        """The same team with other agents (a simplified team)."""
        return replace(self, agents=agents)

    def to_json(self) -> dict[str, Any]:
        """The ``dtcc.team/1`` document."""
        t = self.task
        return {"format": FORMAT, "task": {
            "kind": "pettingzoo", "id": t.id, "team": list(t.team), "opponents": list(t.opponents),
            "features": t.features, "max_cycles": t.max_cycles,
            "inputs": [{"name": s.name, "label": s.label, "unit": s.unit, "low": s.low,
                        "high": s.high} for s in t.inputs],
            "actions": [name for name, _ in t.actions]},
            "agents": [_agent_json(a) for a in self.agents], "metrics": dict(self.metrics),
            "provenance": {"dtcc_version": __version__, **self.provenance}}

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write atomically, after checking that :func:`loads_team` reads it back."""
        doc = self.to_json()
        _check(doc, str(path))
        return write_json(path, doc)


def _agent_json(agent: Agent) -> dict[str, Any]:
    return {"name": agent.name, "tree": to_json(agent.tree),
            "leaves": {str(k): {"action": s.action, "q": list(s.q), "visits": list(s.visits),
                                "coverage": s.coverage} for k, s in sorted(agent.leaves.items())},
            "metrics": dict(agent.metrics), "phenotype": agent.phenotype,
            "genotype": None if agent.genotype is None else list(agent.genotype)}


def _check(doc: Any, source: str) -> dict[str, Any]:
    try:
        DOCUMENT(doc, "document")
    except PolicyError as exc:
        if exc.where == "document":
            raise PolicyError(source, exc.what) from None
        where = exc.where.removeprefix("document.")
        raise PolicyError(f"{source}: {where}", exc.what) from None
    assert isinstance(doc, dict)
    return doc


def _task(doc: dict[str, Any], source: str) -> MultiAgentTask:
    data = doc["task"]
    try:
        known = get_task(data["id"], int(data.get("max_cycles", 500)))
    except DtccError as exc:
        raise PolicyError(f"{source}: task.id", exc.what) from None
    names = [item["name"] for item in data["inputs"]]
    if names != [s.name for s in known.inputs] or data["actions"] != [a for a, _ in known.actions]:
        raise PolicyError(f"{source}: task", f"inputs or actions differ from task {known.id!r}")
    if list(data["team"]) != list(known.team):
        raise PolicyError(f"{source}: task.team", f"not the agents of {known.id!r}")
    return known


def _leaves(raw: dict[str, Any], tree: Tree, n_actions: int, where: str) -> dict[int, LeafStats]:
    ids = {leaf.id for leaf in leaves(tree) if isinstance(leaf.output, Learned)}
    table = {int(k): v for k, v in raw.items()}
    if set(table) != ids:
        raise PolicyError(where, f"leaf ids {sorted(table)} do not match the tree's learned "
                          f"leaves {sorted(ids)}")
    out = {}
    for k, v in table.items():
        action = v.get("action")
        if action is None or action >= n_actions:
            raise PolicyError(f"{where}.{k}.action", f"must be an action in [0, {n_actions})")
        q, visits = tuple(float(x) for x in v.get("q", [])), tuple(v.get("visits", []))
        if q and len(q) != n_actions or visits and len(visits) != n_actions:
            raise PolicyError(f"{where}.{k}", f"q and visits need {n_actions} values")
        out[k] = LeafStats(action, q, visits, v.get("coverage"))
    return out


def _agent(data: dict[str, Any], task: MultiAgentTask, where: str) -> Agent:
    try:
        tree = from_json(data["tree"])
        typecheck(tree, task.signature)
    except DtccError as exc:
        raise PolicyError(f"{where}.tree", exc.what) from None
    genotype = data.get("genotype")
    return Agent(data["name"], tree, _leaves(data.get("leaves", {}), tree, task.n_actions,
                                               f"{where}.leaves"),
                 {k: float(v) for k, v in data.get("metrics", {}).items() if v is not None},
                 data.get("phenotype"), None if genotype is None else tuple(genotype))


def loads_team(text: str, source: str = "<team>") -> Team:
    """A team from JSON text; every problem is one ``PolicyError`` naming the field."""
    doc = _check(parse(text, source), source)
    task = _task(doc, source)
    agents = tuple(_agent(a, task, f"{source}: agents[{i}]") for i, a in enumerate(doc["agents"]))
    if [a.name for a in agents] != list(task.team):
        raise PolicyError(f"{source}: agents", f"need one agent per team member "
                          f"({', '.join(task.team)}) in that order")
    return Team(task, agents, {k: float(v) for k, v in doc.get("metrics", {}).items()
                               if v is not None}, dict(doc.get("provenance", {})))


def load_team(path: str | os.PathLike[str]) -> Team:
    """Read a ``*.team.json`` file."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise PolicyError(str(path), f"cannot read ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise PolicyError(str(path), "not UTF-8 text") from None
    return loads_team(text, str(path))


def resolved_trees(team: Team) -> list[Tree]:
    """Every agent's tree with learned leaves fixed to their recorded actions."""
    trees = []
    for agent in team.agents:
        tree = resolve_leaves(agent.tree, {k: s.action for k, s in agent.leaves.items()})
        check_depth(tree, f"{agent.name}.tree")
        trees.append(tree)
    return trees


# --- what each agent mostly does (the rule sheet's and the code comments' role line) ----


def _action(leaf: Leaf, team: Team) -> str:
    return team.task.actions[leaf.output.k][1] if isinstance(leaf.output, Action) else "?"


def _coverage(team: Team, k: int, tree: Tree) -> dict[int, float]:
    shares = {i: s.coverage for i, s in team.agents[k].leaves.items() if s.coverage is not None}
    return {leaf.id: float(shares.get(leaf.id, 0.0)) for leaf in leaves(tree)}


def _verb(words: str) -> str:
    """``move 1 square left`` -> ``moves 1 square left``; ``no action`` -> ``stays still``."""
    if words == "no action":
        return "stays still"
    head, _, rest = words.partition(" ")
    return f"{head}s {rest}".strip() if head in ("move", "attack") else words


def role(team: Team, k: int, tree: Tree | None = None) -> str:
    """What agent ``k`` mostly does, from its leaves' coverage (or their count)."""
    tree = tree if tree is not None else resolved_trees(team)[k]
    share = _coverage(team, k, tree)
    if not any(share.values()):
        share = {leaf.id: 1.0 for leaf in leaves(tree)}
    total = sum(share.values()) or 1.0
    by_action: dict[str, float] = {}
    for leaf in leaves(tree):
        by_action[_action(leaf, team)] = by_action.get(_action(leaf, team), 0.0) + share[leaf.id]
    moves = {a: v for a, v in by_action.items() if not a.startswith("attack")}
    attacks = sum(v for a, v in by_action.items() if a.startswith("attack"))
    main = max(moves, key=lambda a: moves[a]) if moves else "attacks"
    text = f"mostly {_verb(main)} ({100 * moves.get(main, 0.0) / total:.0f} % of decisions)"
    if attacks > 0:
        return f"{text}; attacks when an enemy is near ({100 * attacks / total:.0f} %)"
    return f"{text}; never attacks"
