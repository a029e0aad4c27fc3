"""What ``dtcc evolve/test/compile/simplify`` call for teams; the commands stay thin.

``is_team_config`` and ``is_team_file`` let the commands dispatch on ``[task] kind =
"team"`` and on ``*.team.json`` (format ``dtcc.team/1``); everything else lives here.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from dtcc.artifacts import ensure_writable_dir, write_text
from dtcc.errors import ConfigError
from dtcc.marl.config import is_team_config, load_team_config
from dtcc.marl.files import is_team_file
from dtcc.marl.finish import finish_team
from dtcc.marl.loop import evolve_team
from dtcc.marl.team import Team, load_team
from dtcc.marl.testing import KEYS, test_random, test_team
from dtcc.run import RunDir
from dtcc.run.progress import ConsoleReporter

__all__ = ["compile_team", "evolve_command", "is_team_config", "is_team_file",
           "simplify_command", "test_command"]


def evolve_command(config: str | Path, out: str | None, *, resume: bool, force: bool,
                   workers: int | None, seed: int | None, generations: int | None,
                   command: str, console: Console) -> Team:
    """Evolve a team from a TOML file (progress on stderr), test it and write its files."""
    cfg = load_team_config(config)
    run = cfg.run
    run = replace(run, out=out) if out is not None else run
    run = replace(run, workers=workers) if workers is not None else run
    run = replace(run, seed=seed) if seed is not None else run
    run = replace(run, generations=generations) if generations is not None else run
    cfg = replace(cfg, run=run)
    reporter = ConsoleReporter(Console(stderr=True, quiet=console.quiet))
    with RunDir(cfg.run.out) as run_dir:
        outcome = evolve_team(cfg, run_dir, resume=resume, force=force, reporter=reporter)
        if not outcome.finished:
            raise ConfigError(str(run_dir.path), "stopped before the last generation "
                              "(checkpoint written); continue with --resume")
        team = finish_team(cfg, run_dir, outcome.best or [], outcome.rows, command)
    console.print(_table(team.metrics, f"{team.task.id}: best team "
                                       f"({cfg.test.episodes} test episodes)"))
    console.print(f"wrote {run_dir.path}/: config.toml log.csv checkpoint.json fitness.png "
                  "best.team.json", soft_wrap=True)
    return team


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


def test_command(path: Path, episodes: int, seed: int, baseline: str | None,
                 as_json: bool, max_cycles: int | None) -> dict[str, Any]:
    """Test a team (or, ``--baseline random``, a random team on the same seeds)."""
    team = load_team(path)
    if baseline is not None and baseline != "random":
        raise ConfigError("--baseline", f"only 'random' is known, got {baseline!r}")
    if baseline == "random":
        metrics, title = test_random(team, episodes, seed, max_cycles), "random team"
    else:
        metrics, title = test_team(team, episodes, seed, max_cycles)[0], path.name
    summary = {key: metrics[key] for key in KEYS}
    summary["episodes"] = int(summary["episodes"])
    if as_json:
        print(json.dumps(summary, sort_keys=True))
    else:
        Console().print(_table(metrics, f"{team.task.id}: {title} ({episodes} episodes, "
                                        f"seed {seed})"))
    return summary


def compile_team(path: Path, target: str, out_dir: Path, name: str) -> list[Path]:
    """Render a team for ``target`` and write the files (rendered first, then written)."""
    from dtcc.marl.emit import render_team

    files = render_team(load_team(path), target, name)
    ensure_writable_dir(out_dir)
    return [write_text(out_dir / file_name, files[file_name]) for file_name in sorted(files)]


def simplify_command(path: Path, out: Path, episodes: int, seed: int, proof_only: bool) -> None:
    """Simplify every agent's tree; print a line per agent; write the simplified team."""
    from dtcc.marl.simplify import simplify_team

    team, lines = simplify_team(load_team(path), episodes, seed, proof_only)
    team.save(out)
    console = Console()
    for line in lines:
        console.print(line, soft_wrap=True, highlight=False)
    console.print(f"wrote {out}")


