"""``dtcc test``: greedy test of a policy file on fresh episodes, or on a CSV table."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.table import Table

from dtcc.errors import ConfigError
from dtcc.policy import Policy, load
from dtcc.review.regions import chosen_inputs, regions_plot, used_inputs
from dtcc.review.robustness import horizon, horizon_plot, noise_curve, noise_plot, parse_sigmas
from dtcc.review.rounding import visited_states
from dtcc.scoring import policy_task, test_policy
from dtcc.tasks import TaskSpec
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


_NOISE_HELP = ("σ of Gaussian input noise; several as '0,0.01,0.02' give the noise curve "
               "(thesis Figure 3.13): a table and a PNG.")


def _test(
    policy_path: Path = typer.Argument(..., metavar="POLICY", help="A *.policy.json file."),
    episodes: int = typer.Option(100, "--episodes", help="Test episodes."),
    seed: int = typer.Option(0, "--seed", help="Seed of the test episode stream (>= 0)."),
    noise: str = typer.Option("0", "--noise", help=_NOISE_HELP),
    horizon: int | None = typer.Option(None, "--horizon", help="Run episodes for up to N "
                                       "steps (thesis Figures 3.11-3.12): a table and a PNG."),
    plot: Path | None = typer.Option(None, "--plot", help="Where the curve's PNG goes "
                                     "(default noise.png / horizon.png here)."),
    regions: bool = typer.Option(False, "--regions", help="Plot the decision regions over "
                                 "the tree's one or two inputs (or --inputs) with the test "
                                 "episodes' states (default regions.png here)."),
    inputs: str | None = typer.Option(None, "--inputs", help="The pair for --regions, e.g. "
                                      "'theta,omega'; other inputs at the states' medians."),
    record: bool = typer.Option(False, "--record", help="Record the curve in POLICY, so its "
                                "rule sheet shows it."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    data: Path | None = typer.Option(
        None, "--data", help="CSV table (tabular policies); every row is scored, training "
                             "rows included (the policy does not record its held-out fold)."),
    baseline: str | None = typer.Option(None, "--baseline", help="Teams and vision "
                                        "pipelines: 'random' tests random actions on the same "
                                        "seeds instead."),
    max_cycles: int | None = typer.Option(None, "--max-cycles", help="Teams: steps per test "
                                          "episode (default: the team file's, 500)."),
    max_steps: int | None = typer.Option(None, "--max-steps", help="Vision pipelines: cap "
                                         "each episode at N steps (default: full episodes)."),
) -> None:
    """Test a policy greedily (learning off), or score a tabular one on a CSV table.

    A team file (``*.team.json``) gets Table 6.5's figures over the test episodes.
    """
    from dtcc.marl.files import is_team_file

    if is_team_file(policy_path):
        from dtcc.marl.cli import test_command

        check_int("--episodes", episodes, 1)
        check_int("--seed", seed, 0)
        if max_cycles is not None:
            check_int("--max-cycles", max_cycles, 1)
        test_command(policy_path, episodes, seed, baseline, as_json, max_cycles)
        return
    if data is None and _vision(policy_path, episodes, seed, baseline, max_steps, as_json):
        return
    if baseline is not None or max_cycles is not None or max_steps is not None:
        raise ConfigError("--baseline", "--baseline applies to team files and vision "
                          "pipelines, --max-cycles to team files, --max-steps to pipelines")
    if data is not None:
        _print(score_table(policy_path, data), f"{policy_path.name} on {data.name}", as_json)
        return
    check_int("--episodes", episodes, 1)
    check_int("--seed", seed, 0)
    try:
        sigmas = parse_sigmas(noise)
    except ValueError as exc:
        raise ConfigError("--noise", str(exc)) from None
    policy = load(policy_path)
    if policy.program.task_kind == "tabular":
        raise ConfigError("dtcc test", f"{policy_path} is a tabular policy: give --data FILE")
    task = policy_task(policy)
    if regions:
        _regions(policy_path, policy, task, inputs, episodes, seed, plot, record)
        return
    if horizon is not None:
        check_int("--horizon", horizon, 1)
        _horizon(policy_path, policy, task, horizon, episodes, seed, plot, record, as_json)
        return
    if len(sigmas) > 1:
        _curve(policy_path, policy, task, sigmas, episodes, seed, plot, record, as_json)
        return
    sigma = check_number("--noise", sigmas[0], 0.0)
    result = test_policy(policy, task, episodes, seed, sigma)
    threshold = task.solve_threshold if math.isfinite(task.solve_threshold) else None
    summary: dict[str, Any] = {
        "mean": result.mean, "std": result.std, "min": result.min, "max": result.max,
        "episodes": len(result.returns), "solved_share": result.solved_share,
        "solved": result.solved, "threshold": threshold, "noise": sigma, "seed": seed}
    _print(summary, f"{task.id}: {policy_path.name}", as_json)


def _vision(path: Path, episodes: int, seed: int, baseline: str | None,
            max_steps: int | None, as_json: bool) -> bool:
    """Test a vision pipeline (a policy with a ``stage``); False for any other policy."""
    policy = load(path)
    if policy.stage is None:
        return False
    from dtcc.vision.cli import test_command

    check_int("--episodes", episodes, 1)
    check_int("--seed", seed, 0)
    if max_steps is not None:
        check_int("--max-steps", max_steps, 1)
    test_command(policy, str(path), episodes, seed, baseline, max_steps, as_json)
    return True


def _curve(path: Path, policy: Policy, task: TaskSpec, sigmas: list[float], episodes: int,
           seed: int, plot: Path | None, record: bool, as_json: bool) -> None:
    points = noise_curve(policy, task, sigmas, episodes, seed)
    threshold = task.solve_threshold if math.isfinite(task.solve_threshold) else None
    figure = noise_plot(_target(plot, "noise.png"), points, f"{task.id}: {path.name}", threshold)
    if record:
        _record(path, policy, {"robustness": [p.to_json() for p in points]}, "noise", figure)
    if as_json:
        typer.echo(json.dumps({"noise": [p.to_json() for p in points], "seed": seed,
                               "episodes": episodes, "plot": str(figure)}, allow_nan=False))
        return
    table = Table(title=f"{task.id}: {path.name} under observation noise")
    for name in ("σ", "mean", "std", "solved share"):
        table.add_column(name, justify="right")
    for p in points:
        share = "—" if p.solved_share is None else f"{p.solved_share:.2f}"
        table.add_row(f"{p.sigma:g}", f"{p.mean:.4g}", f"{p.std:.4g}", share)
    Console().print(table)
    typer.echo(f"wrote {figure}")


def _horizon(path: Path, policy: Policy, task: TaskSpec, steps: int, episodes: int, seed: int,
             plot: Path | None, record: bool, as_json: bool) -> None:
    result = horizon(policy, task, steps, episodes, seed)
    figure = horizon_plot(_target(plot, "horizon.png"), result, f"{task.id} for {steps} steps: "
                                                               f"{path.name}")
    summary = result.to_json()
    if record:
        _record(path, policy, {"horizon": summary}, "horizon", figure)
    summary = {**summary, "seed": seed, "plot": str(figure)}
    if as_json:
        typer.echo(json.dumps(summary, allow_nan=False))
        return
    _print(summary, f"{task.id} for {steps} steps: {path.name}", False)


def _regions(path: Path, policy: Policy, task: TaskSpec, inputs: str | None, episodes: int,
             seed: int, plot: Path | None, record: bool) -> None:
    names = [n.strip() for n in inputs.split(",")] if inputs else None
    chosen = chosen_inputs(policy, names)
    states = visited_states(policy, task, episodes, seed, raw=True)
    others = [policy.program.inputs[i].name for i in used_inputs(policy) if i not in chosen]
    title = f"{task.id}: {path.name}" + (" (other inputs at their medians over the visited "
                                         f"states: {', '.join(others)})" if others else "")
    figure = regions_plot(_target(plot, "regions.png"), policy, chosen, states, title)
    if record:
        _record(path, policy, {}, "regions", figure)
    typer.echo(f"wrote {figure} ({len(states)} visited states)")


def _target(plot: Path | None, default: str) -> Path:
    """Where a PNG goes; its folder is made if missing (as ``compile --out-dir`` does)."""
    target = plot or Path(default)
    target.parent.mkdir(parents=True, exist_ok=True)
    return target


def _record(path: Path, policy: Policy, metrics: dict[str, Any], kind: str,
            figure: Path) -> None:
    """Save the curve (and its figure's path) into the policy file, atomically."""
    figures = dict(policy.metrics.get("figures") or {})
    figures[kind] = str(figure)
    replace(policy, metrics={**policy.metrics, **metrics, "figures": figures}).save(path)


def register(app: typer.Typer) -> None:
    """Add ``test`` to the CLI."""
    app.command("test")(_test)
