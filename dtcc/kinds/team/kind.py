"""The team kind's registration (chapter 6): ``[task] kind = "team"`` and ``*.team.json``.

What ``dtcc evolve/test/compile/simplify`` do with a team lives here; the commands find it
through ``dtcc.kinds.registry``.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

from rich.console import Console
from rich.table import Table

from dtcc.errors import ConfigError
from dtcc.kinds.configured import Configured, configure_toml
from dtcc.kinds.registry import Artifact, RunKind, RunRequest, SimplifyRequest, TestRequest
from dtcc.kinds.team.files import KEYS, TEAM_FORMAT
from dtcc.validate import check_int

if TYPE_CHECKING:
    from dtcc.kinds.team.config import TeamConfig  # noqa: F401 (a string in a base class)
    from dtcc.run import Reporter, RunDir, RunOutcome

__all__ = ["KIND", "TeamRun"]


class TeamRun(Configured["TeamConfig"]):
    """A resolved team config, ready to run."""

    def search(self, run_dir: RunDir, *, resume: bool, force: bool,
               reporter: Reporter) -> RunOutcome[Any]:
        """The team's generations (checkpoint and log only)."""
        from dtcc.kinds.team.loop import evolve_team

        return evolve_team(self.config, run_dir, resume=resume, force=force, reporter=reporter)

    def finish(self, outcome: RunOutcome[Any], command: str, console: Console) -> None:
        """Test the best team, write its files and print Table 6.5's figures."""
        from dtcc.kinds.team.finish import finish_team

        cfg, run_dir = self.config, outcome.run_dir
        team = finish_team(cfg, run_dir, outcome.best or [], outcome.rows, command)
        console.print(_table(team.metrics, f"{team.task.id}: best team "
                                           f"({cfg.test.episodes} test episodes)"))
        console.print(f"wrote {run_dir.path}/: config.toml log.csv checkpoint.json "
                      "fitness.png best.team.json", soft_wrap=True)


def _configure(request: RunRequest) -> TeamRun:
    """The team TOML with the command line's ``[run]`` overrides."""
    from dtcc.kinds.team.config import load_team_config

    return TeamRun(*configure_toml(request, load_team_config, "team"))


def _table(metrics: dict[str, float], title: str) -> Table:
    """Table 6.5's layout: kills and returns rows, mean/std/best/worst, completed."""
    table = Table(title=title)
    for column in ("type", "mean", "std", "best", "worst", "completed"):
        table.add_column(column, justify="left" if column == "type" else "right")
    m = metrics
    table.add_row("team kills", *(f"{m[f'kills_{k}']:.2f}" for k in ("mean", "std", "best",
                                                                    "worst")),
                  f"{100 * m['completed_share']:.1f}%")
    table.add_row("agents' returns", *(f"{m[f'return_{k}']:.2f}" for k in ("mean", "std",
                                                                          "best", "worst")), "")
    return table


def _test(artifact: Artifact, request: TestRequest) -> dict[str, Any]:
    """Test a team (or, ``--baseline random``, a random team on the same seeds)."""
    from dtcc.kinds.team.team import load_team
    from dtcc.kinds.team.testing import test_random, test_team
    from dtcc.tasks.battlefield import MAX_CYCLES

    request.refuse("team files", "noise", "horizon", "plot", "regions", "inputs", "record",
                   "data", "max_steps", "force")
    check_int("--episodes", request.episodes, 1)
    check_int("--seed", request.seed, 0)
    if request.max_cycles is not None:
        check_int("--max-cycles", request.max_cycles, 1, MAX_CYCLES)
    team, baseline = load_team(artifact.path), request.baseline
    if baseline is not None and baseline != "random":
        raise ConfigError("--baseline", f"only 'random' is known, got {baseline!r}")
    episodes, seed, cycles = request.episodes, request.seed, request.max_cycles
    if baseline == "random":
        metrics, title = test_random(team, episodes, seed, cycles), "random team"
    else:
        metrics, title = test_team(team, episodes, seed, cycles)[0], artifact.path.name
    summary: dict[str, Any] = {key: metrics[key] for key in KEYS}
    summary.update(mean=metrics["return_mean"], std=metrics["return_std"],
                   episodes=int(summary["episodes"]), seed=seed)
    if request.as_json:
        print(json.dumps(summary, sort_keys=True))
    else:
        Console().print(_table(metrics, f"{team.task.id}: {title} ({episodes} episodes, "
                                        f"seed {seed})"))
    return summary


def _render(artifact: Artifact, target: str, name: str) -> dict[str, str]:
    """A team's files for ``target``: every agent's tree behind the feature stage."""
    from dtcc.emit import render
    from dtcc.kinds.team.team import load_team

    return render(load_team(artifact.path), target, name)


def _simplify(artifact: Artifact, request: SimplifyRequest) -> None:
    """Simplify every agent's tree; print a line per agent; write the simplified team."""
    from dtcc.kinds.team.simplify import simplify_team
    from dtcc.kinds.team.team import load_team

    if request.data is not None or request.rounded:
        raise ConfigError("dtcc simplify", "--data and --round do not apply to teams")
    team, lines = simplify_team(load_team(artifact.path), request.episodes, request.seed,
                                request.proof_only)
    team.save(request.out)
    out = request.out
    console = Console()
    for line in lines:
        console.print(line, soft_wrap=True, highlight=False)
    console.print(f"wrote {out}")




def _review(artifact: Artifact, agent: str | None) -> Any:
    """One agent's tree as a policy over the stage's 34 features (each in [0, 1])."""
    from dtcc.kinds.team.team import load_team

    team = load_team(artifact.path)
    names = [a.name for a in team.agents]
    if agent is None and len(names) == 1:
        agent = names[0]
    if agent not in names:
        given = "give --agent NAME" if agent is None else f"no agent {agent!r}"
        raise ConfigError("--agent", f"{given}; {artifact.path} holds {', '.join(names)} "
                          "(the tools read one agent's tree over the 34 features)")
    return team.policy(names.index(agent))


KIND = RunKind(
    name="team",
    evolves="one tree per agent of a team, leaves by independent Q-learning (chapter 6)",
    sections=("task", "grammar", "ge", "iql", "team", "test", "run"),
    metrics=KEYS,
    targets=("python", "c", "markdown"),
    configure=_configure,
    claims=lambda artifact: artifact.format == TEAM_FORMAT
    or artifact.path.name.endswith(".team.json"),
    test=_test,
    render=_render,
    simplify=_simplify,
    review=_review,
)
