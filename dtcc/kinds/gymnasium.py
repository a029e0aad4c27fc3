"""A gymnasium run, configured: what the discrete and the continuous kinds share.

Both read the same ``RunConfig`` (``[task] [grammar] [ge] [qlearning] [fitness] [test] [run]``,
plus ``[coevo]`` for continuous actions), load the grammar against the task before the run
directory is touched, and end the same way: the best tree tested, simplified and emitted
(``dtcc.kinds.outputs``). They differ only in the search a run drives, which each kind hands
in as ``search``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from rich.console import Console
from rich.table import Table

from dtcc.config import RunConfig
from dtcc.errors import ConfigError
from dtcc.grammar import Grammar
from dtcc.ir import to_text
from dtcc.kinds.configured import Configured
from dtcc.kinds.registry import RunRequest
from dtcc.kinds.reports import removals, simplify_report
from dtcc.kinds.workspace import grammar_for, resolve_config, task_for
from dtcc.run import Reporter, RunDir, RunOutcome
from dtcc.tasks import TaskSpec

__all__ = ["GymnasiumRun", "Search", "configure_gymnasium"]

Search = Callable[..., RunOutcome[Any]]
"""``search(config, run_dir, *, resume, force, reporter, grammar)``: a kind's generations."""


@dataclass(frozen=True)
class GymnasiumRun(Configured[RunConfig]):
    """A resolved gymnasium config with its task and grammar, ready to run."""

    task: TaskSpec
    grammar: Grammar
    searcher: Search

    def search(self, run_dir: RunDir, *, resume: bool, force: bool,
               reporter: Reporter) -> RunOutcome[Any]:
        """The kind's generations (checkpoint and log only)."""
        return self.searcher(self.config, run_dir, resume=resume, force=force,
                             reporter=reporter, grammar=self.grammar)

    def finish(self, outcome: RunOutcome[Any], command: str, console: Console) -> None:
        """Test, simplify and emit the best tree; print the summary."""
        from dtcc.kinds.outputs import finish

        if outcome.best is None:
            raise ConfigError(str(outcome.run_dir.path), "no valid individual was found; the "
                              "genotype may be too short for the grammar")
        finished = finish(self.config, outcome.run_dir, self.task, self.grammar, outcome.best,
                          outcome.rows, command)
        _summary(console, outcome.run_dir, finished)


def configure_gymnasium(request: RunRequest, searcher: Search) -> GymnasiumRun:
    """The request's config (or --grammar/--env defaults) with its overrides, checked."""
    cfg = resolve_config(request.config, request.grammar, request.env,
                         {"out": request.out, "seed": request.seed,
                          "workers": request.workers, "generations": request.generations,
                          "population": request.population})
    scheduler = cfg.run.scheduler
    cfg = replace(cfg, run=replace(cfg.run, scheduler=None))  # not part of the run's identity
    task = task_for(cfg)
    return GymnasiumRun(cfg, scheduler, task, grammar_for(cfg, task), searcher)


def _summary(console: Console, run_dir: RunDir, finished: Any) -> None:
    m = finished.policy.metrics
    table = Table(title="best policy", show_header=False)
    for key in ("train_mean", "test_mean", "test_std", "solved_share", "complexity_M",
                "splits", "depth"):
        value = m.get(key)
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    console.print(table)
    tree = finished.simplified.policy.program.tree
    names = [spec.name for spec in finished.simplified.policy.program.inputs]
    console.print(f"simplified rules: {to_text(tree, names=names)}", soft_wrap=True)
    console.print(simplify_report(finished.simplified))
    console.print(removals(finished.simplified), soft_wrap=True)
    figures = "fitness.png actions.png" if run_dir.actions_plot.exists() else "fitness.png"
    console.print(f"wrote {run_dir.path}/: config.toml log.csv checkpoint.json {figures} "
                  "best.policy.json simplified.policy.json "
                  + " ".join(p.name for p in finished.outputs), soft_wrap=True)
