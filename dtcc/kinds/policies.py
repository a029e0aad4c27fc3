"""What the artefact commands do with a gymnasium policy (discrete or continuous actions).

Both gymnasium kinds write the same ``*.policy.json`` and test it the same way: greedy
episodes, the noise curve and the horizon of thesis Figures 3.11-3.13, the decision
regions; its simplification is ``dtcc.passes.simplify`` with the optional rounding. So the
two kinds share these functions rather than one kind importing the other.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.table import Table

from dtcc.artifacts import check_output
from dtcc.errors import ConfigError, DtccError
from dtcc.kinds.registry import (
    Artifact,
    RunKind,
    RunRequest,
    SimplifyRequest,
    TestRequest,
    section,
    single_policy,
)
from dtcc.policy import Policy, load
from dtcc.tasks import TaskSpec
from dtcc.validate import check_int, check_number

__all__ = ["claims_gymnasium", "gymnasium_kind", "print_figures", "render_policy",
           "simplify_policy", "test_policy_file"]


def gymnasium_kind(name: str, evolves: str, sections: tuple[str, ...],
                   search: Callable[..., Any]) -> RunKind:
    """A gymnasium kind: its policies are tested, compiled and reviewed alike.

    ``search`` is the kind's ``search(config, run_dir, *, resume, force, reporter,
    grammar)``; ``name`` is also the policies' output kind it claims.
    """
    def configure(request: RunRequest) -> Any:
        from dtcc.kinds.gymnasium import configure_gymnasium

        return configure_gymnasium(request, search)

    return RunKind(
        name=name, evolves=evolves, sections=sections,
        metrics=("min", "max", "solved_share", "solved", "threshold", "noise"),
        targets=("python", "c", "markdown"), configure=configure,
        claims=lambda artifact: claims_gymnasium(artifact, name), test=test_policy_file,
        render=render_policy, simplify=simplify_policy, review=single_policy, searcher=search)


def claims_gymnasium(artifact: Artifact, outputs: str) -> bool:
    """A gymnasium policy file whose outputs are of kind ``outputs`` (no vision stage)."""
    if section(artifact, "stage") is not None:
        return False
    if section(artifact, "task", "kind") not in (None, "gymnasium"):
        return False
    kind = section(artifact, "task", "outputs", "kind")
    return kind == outputs or (outputs == "discrete" and kind != "continuous")


def print_figures(summary: dict[str, Any], title: str, as_json: bool) -> None:
    """One JSON object, or a two-column table."""
    if as_json:
        typer.echo(json.dumps(summary, allow_nan=False))
        return
    table = Table(title=title, show_header=False)
    for key, value in summary.items():
        shown = "—" if value is None else value
        table.add_row(key, f"{shown:.4g}" if isinstance(shown, float) else str(shown))
    Console().print(table)


def test_policy_file(artifact: Artifact, request: TestRequest) -> dict[str, Any]:
    """``dtcc test`` of a gymnasium policy: greedy episodes, or a curve, or the regions."""
    from dtcc.review.robustness import parse_sigmas
    from dtcc.rl.scoring import policy_task, test_policy

    request.refuse("gymnasium policies", "baseline", "max_cycles", "max_steps", "data")
    check_int("--episodes", request.episodes, 1)
    check_int("--seed", request.seed, 0)
    try:
        sigmas = parse_sigmas(request.noise)
    except ValueError as exc:
        raise ConfigError("--noise", str(exc)) from None
    if request.horizon is not None:
        check_int("--horizon", request.horizon, 1)
    path, policy = artifact.path, load(artifact.path)
    task = policy_task(policy)
    if request.regions:
        return _regions(path, policy, task, request, _target(request, path, "regions.png"))
    if request.horizon is not None:
        return _horizon(path, policy, task, request, _target(request, path, "horizon.png"))
    if len(sigmas) > 1:
        return _curve(path, policy, task, sigmas, request, _target(request, path, "noise.png"))
    sigma = check_number("--noise", sigmas[0], 0.0)
    result = test_policy(policy, task, request.episodes, request.seed, sigma)
    threshold = task.solve_threshold if math.isfinite(task.solve_threshold) else None
    summary: dict[str, Any] = {
        "mean": result.mean, "std": result.std, "min": result.min, "max": result.max,
        "episodes": len(result.returns), "solved_share": result.solved_share,
        "solved": result.solved, "threshold": threshold, "noise": sigma, "seed": request.seed}
    print_figures(summary, f"{task.id}: {path.name}", request.as_json)
    return summary


def _curve(path: Path, policy: Policy, task: TaskSpec, sigmas: list[float],
           request: TestRequest, target: Path) -> dict[str, Any]:
    from dtcc.review.robustness import noise_curve, noise_plot

    points = noise_curve(policy, task, sigmas, request.episodes, request.seed)
    threshold = task.solve_threshold if math.isfinite(task.solve_threshold) else None
    figure = noise_plot(target, points, f"{task.id}: {path.name}", threshold)
    if request.record:
        _record(path, policy, {"robustness": [p.to_json() for p in points]}, "noise", figure)
    summary = {"noise": [p.to_json() for p in points], "seed": request.seed,
               "episodes": request.episodes, "plot": str(figure)}
    if request.as_json:
        typer.echo(json.dumps(summary, allow_nan=False))
        return summary
    table = Table(title=f"{task.id}: {path.name} under observation noise")
    for name in ("σ", "mean", "std", "solved share"):
        table.add_column(name, justify="right")
    for p in points:
        share = "—" if p.solved_share is None else f"{p.solved_share:.2f}"
        table.add_row(f"{p.sigma:g}", f"{p.mean:.4g}", f"{p.std:.4g}", share)
    Console().print(table)
    typer.echo(f"wrote {figure}")
    return summary


def _horizon(path: Path, policy: Policy, task: TaskSpec, request: TestRequest,
             target: Path) -> dict[str, Any]:
    from dtcc.review.robustness import horizon, horizon_plot

    steps = request.horizon or 0
    result = horizon(policy, task, steps, request.episodes, request.seed)
    title = f"{task.id} for {steps} steps: {path.name}"
    figure = horizon_plot(target, result, title)
    summary = result.to_json()
    if request.record:
        _record(path, policy, {"horizon": summary}, "horizon", figure)
    summary = {**summary, "seed": request.seed, "plot": str(figure)}
    print_figures(summary, title, request.as_json)
    return summary


def _regions(path: Path, policy: Policy, task: TaskSpec, request: TestRequest,
             target: Path) -> dict[str, Any]:
    from dtcc.review.regions import chosen_inputs, regions_plot, used_inputs
    from dtcc.review.rounding import visited_states

    names = [n.strip() for n in request.inputs.split(",")] if request.inputs else None
    if names is not None and len(set(names)) != len(names):
        raise ConfigError("--inputs", f"names an input twice ({request.inputs!r}); give two "
                          "different inputs")
    chosen = chosen_inputs(policy, names)
    states = visited_states(policy, task, request.episodes, request.seed, raw=True)
    others = [policy.program.inputs[i].name for i in used_inputs(policy) if i not in chosen]
    title = f"{task.id}: {path.name}" + (" (other inputs at their medians over the visited "
                                         f"states: {', '.join(others)})" if others else "")
    figure = regions_plot(target, policy, chosen, states, title)
    if request.record:
        _record(path, policy, {}, "regions", figure)
    typer.echo(f"wrote {figure} ({len(states)} visited states)")
    return {"plot": str(figure), "states": len(states), "seed": request.seed}


def _target(request: TestRequest, policy: Path, default: str) -> Path:
    """Where a PNG goes, checked before the episodes run; its folder is made if missing.

    An existing file there is the user's unless ``--force`` says otherwise; the policy file
    itself is never a figure's target.
    """
    target = check_output(request.plot or Path(default), force=request.force,
                          inputs=(policy,))
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DtccError(str(target.parent), f"cannot make this folder ({exc.strerror})"
                        ) from None
    return target


def _record(path: Path, policy: Policy, metrics: dict[str, Any], kind: str,
            figure: Path) -> None:
    """Save the curve (and its figure's path) into the policy file, atomically."""
    figures = dict(policy.metrics.get("figures") or {})
    figures[kind] = str(figure)
    replace(policy, metrics={**policy.metrics, **metrics, "figures": figures}).save(path)
    typer.echo(f"recorded the {kind} figures in {path} (its rule sheet shows them)", err=True)


def render_policy(artifact: Artifact, target: str, name: str) -> dict[str, str]:
    """``dtcc compile`` of a policy with no stage beyond the registered feature stages."""
    from dtcc.emit import render

    return render(load(artifact.path), target, name)


def simplify_policy(artifact: Artifact, request: SimplifyRequest) -> None:
    """Proven passes, then (unless ``proof_only``) visit pruning; optionally rounding."""
    from dtcc.kinds.reports import removals, simplify_report
    from dtcc.passes.simplify import simplify
    from dtcc.review.rounding import round_policy
    from dtcc.rl.scoring import policy_task

    policy = load(artifact.path)
    if request.data is not None:
        raise ConfigError("--data", "applies to tabular policies; this one runs episodes in "
                                    f"{policy.program.task_id}")
    task = policy_task(policy, "dtcc simplify")
    result = simplify(policy, task, request.episodes, request.seed, request.proof_only)
    final, lines = result.policy, list[str]()
    if request.rounded:
        final, lines = round_policy(final, task, request.episodes, request.seed,
                                    request.round_mode)
    final.save(request.out)
    console = Console()
    console.print(simplify_report(result))
    console.print(removals(result), soft_wrap=True)
    for line in lines:
        console.print(line, soft_wrap=True)
    console.print(f"wrote {request.out}")
