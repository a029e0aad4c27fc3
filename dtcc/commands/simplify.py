"""``dtcc simplify``: proven and empirical simplification of a policy file, with a report."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from dtcc.errors import ConfigError
from dtcc.policy import load
from dtcc.review.rounding import round_policy
from dtcc.scoring import policy_task
from dtcc.simplify import Figures, Simplified, simplify, simplify_table
from dtcc.validate import check_int

__all__ = ["register", "removals", "report"]


def _cell(value: float | int | None) -> str:
    if value is None:
        return "—"
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def report(result: Simplified) -> Table:
    """The before/after table and which removals are proven and which are empirical."""
    table = Table(title="simplification")
    table.add_column("")
    for name in ("splits", "leaves", "depth", "M", "test mean"):
        table.add_column(name, justify="right")

    def row(label: str, f: Figures) -> None:
        table.add_row(label, *(_cell(v) for v in (f.splits, f.leaves, f.depth,
                                                   f.complexity_M, f.test_mean)))

    row("before", result.before)
    row("after", result.after)
    return table


def removals(result: Simplified) -> str:
    """Which removals rest on a proof and which only on the test episodes."""
    return (f"splits removed: {result.proven_removed} proven (algebra, deadcode, merge), "
            f"{result.empirical_removed} empirical (never visited in the test episodes)")


_DATA_HELP = ("CSV table, for tabular policies: score before and after on every row "
              "(training rows included) and check that no decision changed.")


def _simplify(
    policy_path: Path = typer.Argument(..., metavar="POLICY", help="A *.policy.json file."),
    out: Path = typer.Option(..., "-o", "--out", help="Where to write the simplified policy."),
    episodes: int = typer.Option(100, "--episodes", help="Test episodes for visits and scores."),
    seed: int = typer.Option(0, "--seed", help="Seed of the test episode stream (>= 0)."),
    proof_only: bool = typer.Option(False, "--proof-only", help="Only the proven passes."),
    data: Path | None = typer.Option(None, "--data", help=_DATA_HELP),
    rounded: bool = typer.Option(False, "--round", help="Then round every constant to the "
                                 "shortest decimal that keeps every decision on the test "
                                 "episodes' states (and the test score)."),
) -> None:
    """Simplify a policy: proven rewrites, then (unless --proof-only) visit pruning.

    A tabular policy has no environment to count visits in: it gets the proven passes only
    (which keep every decision, so its held-out scores stay exact); --data scores it.
    """
    check_int("--episodes", episodes, 1)
    check_int("--seed", seed, 0)
    from dtcc.marl.files import is_team_file

    if is_team_file(policy_path):  # a team: every agent's tree, visits from team episodes
        if data is not None or rounded:
            raise ConfigError("dtcc simplify", "--data and --round do not apply to teams")
        from dtcc.marl.cli import simplify_command

        simplify_command(policy_path, out, episodes, seed, proof_only)
        return
    policy = load(policy_path)
    if policy.program.task_kind == "tabular":
        result = simplify_table(policy, data)
    elif data is not None:
        raise ConfigError("--data", "applies to tabular policies; this one runs episodes in "
                                    f"{policy.program.task_id}")
    else:
        result = simplify(policy, policy_task(policy, "dtcc simplify"), episodes, seed,
                          proof_only)
    console = Console()
    final = result.policy
    if rounded:
        if policy.program.task_kind == "tabular":
            raise ConfigError("--round", "needs test episodes; tabular policies are not rounded")
        final, lines = round_policy(final, policy_task(policy, "dtcc simplify"), episodes, seed)
    final.save(out)
    console.print(report(result))
    console.print(removals(result), soft_wrap=True)
    if rounded:
        for line in lines:
            console.print(line, soft_wrap=True)
    console.print(f"wrote {out}")


def register(app: typer.Typer) -> None:
    """Add ``simplify`` to the CLI."""
    app.command("simplify")(_simplify)
