"""The vision kind's registration (chapter 5): ``[task] kind = "vision"`` and pipeline files.

A pipeline is a policy file whose ``stage`` is a vision stage (kernels before the tree);
what ``dtcc evolve/test/compile/simplify`` do with one lives here, found through
``dtcc.kinds.registry``.
"""

from __future__ import annotations

import json
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from rich.console import Console
from rich.table import Table

from dtcc.errors import ConfigError
from dtcc.kinds.configured import Configured, configure_toml
from dtcc.kinds.registry import Artifact, RunKind, RunRequest, SimplifyRequest, TestRequest, section
from dtcc.validate import check_int

if TYPE_CHECKING:
    from dtcc.kinds.vision.config import VisionConfig  # noqa: F401 (a string in a base class)
    from dtcc.run import Reporter, RunDir, RunOutcome

__all__ = ["KIND", "VisionRun"]


class VisionRun(Configured["VisionConfig"]):
    """A resolved vision config, ready to run."""

    def search(self, run_dir: RunDir, *, resume: bool, force: bool,
               reporter: Reporter) -> RunOutcome[Any]:
        """The kernels × trees generations (checkpoint and log only)."""
        from dtcc.kinds.vision.run import evolve_pipeline

        return evolve_pipeline(self.config, run_dir, resume=resume, force=force,
                               reporter=reporter)

    def finish(self, outcome: RunOutcome[Any], command: str, console: Console) -> None:
        """Test the best pair, write its policy and figures, print Table 5.2's figures."""
        from dtcc.kinds.vision.finish import finish_pipeline

        if outcome.best is None:
            raise ConfigError(str(outcome.run_dir.path), "no pair was evaluated")
        policy = finish_pipeline(self.config, outcome.run_dir, outcome.best, outcome.rows,
                                 command)
        m = policy.metrics
        table = Table(title=f"{self.config.task.env}: best pipeline", show_header=False)
        for key in ("train_mean", "test_mean", "test_std", "test_min", "test_max",
                    "test_episodes", "complexity_M", "depth", "splits"):
            value = m.get(key)
            table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
        rows = outcome.rows
        saved = sum(r["evaluations"] for r in rows) / max(1, sum(r["pairs"] for r in rows))
        console.print(table)
        # Below the table, not its caption: a caption wraps to the table's narrow width.
        console.print(f"{1 - saved:.0%} of pair evaluations saved by clustering; wrote "
                      f"{outcome.run_dir.path}/: config.toml log.csv checkpoint.json "
                      "fitness.png evaluations.png best.policy.json simplified.policy.json",
                      soft_wrap=True, highlight=False)


def _configure(request: RunRequest) -> VisionRun:
    """The vision TOML with the command line's ``[run]`` overrides."""
    from dtcc.kinds.vision.config import load_vision_config

    return VisionRun(*configure_toml(request, load_vision_config, "vision"))


def _test(artifact: Artifact, request: TestRequest) -> dict[str, Any]:
    """``dtcc test`` of a pipeline (or ``--baseline random`` on the same episodes)."""
    from dtcc.kinds.vision.pipeline import pipeline_parts
    from dtcc.kinds.vision.testing import baseline_returns, pipeline_returns, summary
    from dtcc.policy import load

    request.refuse("vision pipelines", "noise", "horizon", "plot", "regions", "inputs",
                   "record", "data", "max_cycles", "force")
    check_int("--episodes", request.episodes, 1)
    check_int("--seed", request.seed, 0)
    if request.max_steps is not None:
        check_int("--max-steps", request.max_steps, 1)
    source, episodes, seed = str(artifact.path), request.episodes, request.seed
    policy = load(artifact.path)
    stage, tree = pipeline_parts(policy, source)
    env_id, baseline = policy.program.task_id, request.baseline
    if baseline is not None:
        if baseline != "random":
            raise ConfigError("--baseline", f"must be 'random', got {baseline!r}")
        returns = baseline_returns(env_id, episodes, seed, request.max_steps)
    else:
        returns = pipeline_returns(stage, tree, env_id, episodes, seed, request.max_steps)
    result: dict[str, Any] = {**summary(returns), "seed": seed,
                              "policy": "random" if baseline else source}
    if request.as_json:
        print(json.dumps(result, allow_nan=False))
        return result
    table = Table(title=f"{env_id}: {result['policy']}", show_header=False)
    for key, value in result.items():
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    Console().print(table)
    return result


def _render(artifact: Artifact, target: str, name: str) -> dict[str, str]:
    """A pipeline's files for ``target`` (python, c, markdown): its stage, then its tree."""
    from dtcc.emit import render
    from dtcc.policy import load

    return render(load(artifact.path), target, name)


def _simplify(artifact: Artifact, request: SimplifyRequest) -> None:
    """A pipeline is simplified by its run: say so, and where to find the result."""
    raise ConfigError("dtcc simplify", f"{artifact.path} is a vision pipeline: its run already "
                      "applied the proven passes to the tree and wrote simplified.policy.json "
                      "beside best.policy.json (visit pruning needs the emulator's frames)")


def _review(artifact: Artifact, agent: str | None) -> Any:
    """The pipeline's tree as a policy over the stage's outputs: kernel coordinates.

    Each input is a best-match coordinate, in [0, 91] as the policy declares; the review
    tools reason over those (an observation for ``explain`` is the 2k coordinates).
    """
    from dtcc.policy import load

    if agent is not None:
        raise ConfigError("--agent", f"applies to team files; {artifact.path} is a pipeline")
    policy = load(artifact.path)
    return replace(policy, stage=None)


KIND = RunKind(
    name="vision",
    evolves="convolution kernels (CMA-ES) and a tree over their coordinates (GP), "
            "co-evolved on Atari frames (chapter 5)",
    sections=("task", "vision", "tree", "fitness", "clustering", "test", "run"),
    metrics=("min", "max", "policy"),
    targets=("python", "c", "markdown"),
    configure=_configure,
    claims=lambda artifact: section(artifact, "stage", "kind") == "vision",
    test=_test,
    render=_render,
    simplify=_simplify,
    review=_review,
)
