"""``dtcc test``: greedy test of a policy file on fresh episodes."""

from __future__ import annotations

import json
from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from dtcc.errors import ConfigError
from dtcc.policy import load
from dtcc.scoring import test_policy
from dtcc.tabular.cli import test_command
from dtcc.tasks import get_task

__all__ = ["register"]


def _test(
    policy_path: Path = typer.Argument(..., metavar="POLICY", help="A *.policy.json file."),
    episodes: int = typer.Option(100, "--episodes", help="Test episodes."),
    seed: int = typer.Option(0, "--seed", help="Seed of the test episode stream."),
    noise: float = typer.Option(0.0, "--noise", help="σ of Gaussian input noise."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    data: Path | None = typer.Option(None, "--data", help="CSV table (tabular policies)."),
) -> None:
    """Test a policy greedily (learning off), or score a tabular one on a CSV table."""
    if data is not None:
        test_command(policy_path, data, as_json=as_json)
        return
    if episodes < 1 or noise < 0:
        raise ConfigError("dtcc test", "need --episodes >= 1 and --noise >= 0")
    policy = load(policy_path)
    if policy.program.task_kind == "tabular":
        raise ConfigError("dtcc test", f"{policy_path} is a tabular policy: give --data FILE")
    task = get_task(policy.program.task_id)
    result = test_policy(policy, task, episodes, seed, noise)
    summary = {"mean": result.mean, "std": result.std, "min": result.min, "max": result.max,
               "episodes": len(result.returns), "solved_share": result.solved_share,
               "solved": result.solved, "threshold": task.solve_threshold, "noise": noise,
               "seed": seed}
    if as_json:
        typer.echo(json.dumps(summary))
        return
    table = Table(title=f"{task.id}: {policy_path.name}", show_header=False)
    for key, value in summary.items():
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    Console().print(table)


def register(app: typer.Typer) -> None:
    """Add ``test`` to the CLI."""
    app.command("test")(_test)
