"""``dtcc test``: greedy test of a policy file on fresh episodes, or on a CSV table."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.table import Table

from dtcc.errors import ConfigError
from dtcc.policy import load
from dtcc.scoring import policy_task, test_policy
from dtcc.validate import check_int, check_number

__all__ = ["register", "score_table"]

SCOPE = "every row of the table, training rows included"
"""What ``--data`` scores: a policy file does not record which rows its run held out."""


def score_table(policy_path: Path, data: Path) -> dict[str, Any]:
    """A tabular policy's scores on every row of ``data``; undefined scores are ``None``.

    An accuracy over no known labels is NaN, which is not JSON: it is reported as null.
    """
    from dtcc.tabular import score_policy

    scores = score_policy(load(policy_path), data)
    clean = {k: None if isinstance(v, float) and not math.isfinite(v) else v
             for k, v in scores.items()}
    return {**clean, "scope": SCOPE}


def _print(summary: dict[str, Any], title: str, as_json: bool) -> None:
    if as_json:
        typer.echo(json.dumps(summary, allow_nan=False))
        return
    table = Table(title=title, show_header=False)
    for key, value in summary.items():
        shown = "—" if value is None else value
        table.add_row(key, f"{shown:.4g}" if isinstance(shown, float) else str(shown))
    Console().print(table)


def _test(
    policy_path: Path = typer.Argument(..., metavar="POLICY", help="A *.policy.json file."),
    episodes: int = typer.Option(100, "--episodes", help="Test episodes."),
    seed: int = typer.Option(0, "--seed", help="Seed of the test episode stream (>= 0)."),
    noise: float = typer.Option(0.0, "--noise", help="σ of Gaussian input noise."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    data: Path | None = typer.Option(
        None, "--data", help="CSV table (tabular policies); every row is scored, training "
                             "rows included (the policy does not record its held-out fold)."),
) -> None:
    """Test a policy greedily (learning off), or score a tabular one on a CSV table."""
    if data is not None:
        _print(score_table(policy_path, data), f"{policy_path.name} on {data.name}", as_json)
        return
    check_int("--episodes", episodes, 1)
    check_int("--seed", seed, 0)
    sigma = check_number("--noise", noise, 0.0)
    policy = load(policy_path)
    if policy.program.task_kind == "tabular":
        raise ConfigError("dtcc test", f"{policy_path} is a tabular policy: give --data FILE")
    task = policy_task(policy)
    result = test_policy(policy, task, episodes, seed, sigma)
    threshold = task.solve_threshold if math.isfinite(task.solve_threshold) else None
    summary: dict[str, Any] = {
        "mean": result.mean, "std": result.std, "min": result.min, "max": result.max,
        "episodes": len(result.returns), "solved_share": result.solved_share,
        "solved": result.solved, "threshold": threshold, "noise": sigma, "seed": seed}
    _print(summary, f"{task.id}: {policy_path.name}", as_json)


def register(app: typer.Typer) -> None:
    """Add ``test`` to the CLI."""
    app.command("test")(_test)
