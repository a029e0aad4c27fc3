"""After a team run: the final team (each seat's best), its test, the team file, the figure.

The final team is the best individual of every population with the leaves it learned in
the evaluation that gave it its fitness (thesis 6.2.3); it is tested greedily over unseen
episodes (Table 6.5) and written as ``best.team.json`` with each leaf's test coverage.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path

from dtcc.curves import BLUE, ORANGE, RED, Curve, curves_png
from dtcc.errors import ConfigError
from dtcc.ir.nodes import Learned
from dtcc.ir.parse import parse
from dtcc.ir.walk import leaves
from dtcc.kinds.team.best import AgentBest
from dtcc.kinds.team.config import TeamConfig
from dtcc.kinds.team.team import Agent, Team, shape_metrics
from dtcc.kinds.team.testing import test_team, with_coverage
from dtcc.kinds.workspace import resolve_grammar
from dtcc.policy import LeafStats
from dtcc.run import LogRows, RunDir
from dtcc.tasks.battlefield import MultiAgentTask, get_task

__all__ = ["build_team", "finish_team", "team_plot"]


def _agent(name: str, best: AgentBest, task: MultiAgentTask) -> Agent:
    tree = parse(best.phenotype, task.signature)
    table = {}
    for leaf in leaves(tree):
        if isinstance(leaf.output, Learned):
            q = best.leaves.q[leaf.id]
            visits = tuple(best.leaves.visits[leaf.id])
            table[leaf.id] = LeafStats(q.index(max(q)), tuple(q), visits)
    metrics = {"fitness": best.fitness, "generation": float(best.generation),
               **shape_metrics(tree)}
    return Agent(name, tree, table, metrics, best.phenotype, tuple(best.genotype))


def build_team(config: TeamConfig, bests: Sequence[AgentBest | None], command: str) -> Team:
    """The team of every seat's best (an error if a seat never had a valid tree)."""
    task = get_task(config.task.env, config.test.max_cycles)
    if any(b is None for b in bests):
        raise ConfigError("team", "a population found no valid individual; the genotype may "
                          "be too short for the grammar")
    agents = tuple(_agent(name, b, task) for name, b in zip(task.team, bests, strict=True)
                   if b is not None)
    path = resolve_grammar(config.grammar.path, config.base_dir)
    provenance = {"grammar": path.name, "command": command, "mode": config.team.mode,
                  "grammar_sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
                  "seed": config.run.seed, "generations": config.run.generations}
    return Team(task, agents, {}, provenance)


def team_plot(path: Path, rows: LogRows, title: str) -> Path:
    """Max and mean fitness per generation (thesis Figure 6.3), and the teams' kills."""
    gens = [int(r["generation"]) for r in rows]
    curves = [Curve("max", [r["best"] for r in rows], BLUE, 2.0),
              Curve("mean (valid)", [r["mean"] for r in rows], ORANGE),
              Curve("mean team kills", [r["kills_mean"] for r in rows], RED, dashed=True,
                    right=True)]
    return curves_png(path, gens, curves, title=title,
                      ylabel="fitness (70th percentile of returns)",
                      right_label="team kills per episode")


def finish_team(config: TeamConfig, run_dir: RunDir, bests: Sequence[AgentBest | None],
                rows: LogRows, command: str) -> Team:
    """Build, test and write the final team and the figure; the tested team."""
    team = build_team(config, bests, command)
    metrics, visits = test_team(team, config.test.episodes, config.run.seed,
                                config.test.max_cycles, config.fitness.backend)
    team = with_coverage(team, visits)
    team = Team(team.task, team.agents, metrics, team.provenance)
    team.save(run_dir.file("best.team.json"))
    team_plot(run_dir.plot, rows, f"{team.task.id} ({config.team.mode})")
    return team
