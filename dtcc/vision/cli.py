"""What the ``dtcc`` commands call for vision pipelines; the CLI stays a thin layer.

``dtcc evolve`` dispatches here on ``[task] kind = "vision"``, ``dtcc test`` and ``dtcc
compile`` on a policy file that carries a vision ``stage``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from dtcc.errors import ConfigError
from dtcc.policy import Policy
from dtcc.run import RunDir
from dtcc.run.progress import ConsoleReporter
from dtcc.vision.config import is_vision_config, load_vision_config
from dtcc.vision.pipeline import is_pipeline, pipeline_parts
from dtcc.vision.testing import baseline_returns, pipeline_returns, summary

__all__ = ["evolve_command", "is_pipeline", "is_vision_config", "render_pipeline",
           "test_command"]


def evolve_command(config: Path, overrides: dict[str, Any], *, resume: bool, force: bool,
                   command: str, quiet: bool) -> None:
    """Evolve, test and write a pipeline; print its figures (exit 130 when interrupted)."""
    from dtcc.vision.finish import finish_pipeline
    from dtcc.vision.run import evolve_pipeline

    cfg = load_vision_config(config, overrides)
    reporter = ConsoleReporter(Console(stderr=True, quiet=quiet))
    with RunDir(cfg.run.out) as run_dir:
        outcome = evolve_pipeline(cfg, run_dir, resume=resume, force=force, reporter=reporter)
        if not outcome.finished:
            Console(stderr=True).print(f"stopped (checkpoint written); continue with: dtcc "
                                       f"evolve {config} --out {run_dir.path} --resume")
            raise SystemExit(130)
        if outcome.best is None:
            raise ConfigError(str(run_dir.path), "no pair was evaluated")
        policy = finish_pipeline(cfg, run_dir, outcome.best, outcome.rows, command)
    m = policy.metrics
    table = Table(title=f"{cfg.task.env}: best pipeline", show_header=False)
    for key in ("train_mean", "test_mean", "test_std", "test_min", "test_max",
                "test_episodes", "complexity_M", "depth", "splits"):
        value = m.get(key)
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    saved = sum(r["evaluations"] for r in outcome.rows) / max(1, sum(r["pairs"]
                                                                     for r in outcome.rows))
    table.caption = (f"{1 - saved:.0%} of pair evaluations saved by clustering; wrote "
                     f"{run_dir.path}/: config.toml log.csv checkpoint.json fitness.png "
                     "evaluations.png best.policy.json simplified.policy.json")
    Console(quiet=quiet).print(table)


def test_command(policy: Policy, source: str, episodes: int, seed: int, baseline: str | None,
                 max_steps: int | None, as_json: bool) -> None:
    """``dtcc test`` of a pipeline (or ``--baseline random`` on the same episodes)."""
    stage, tree = pipeline_parts(policy, source)
    env_id = policy.program.task_id
    if baseline is not None:
        if baseline != "random":
            raise ConfigError("--baseline", f"must be 'random', got {baseline!r}")
        returns = baseline_returns(env_id, episodes, seed, max_steps)
    else:
        returns = pipeline_returns(stage, tree, env_id, episodes, seed, max_steps)
    result: dict[str, Any] = {**summary(returns), "seed": seed,
                              "policy": "random" if baseline else source}
    if as_json:
        print(json.dumps(result, allow_nan=False))
        return
    table = Table(title=f"{env_id}: {result['policy']}", show_header=False)
    for key, value in result.items():
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    Console().print(table)


def render_pipeline(policy: Policy, target: str, name: str) -> dict[str, str]:
    """A pipeline's files for ``target`` (python, c, markdown)."""
    from dtcc.vision.emit import render

    return render(policy, target, name)
