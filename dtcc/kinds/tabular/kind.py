"""The tabular kind's registration (chapter 7.2): ``[task] kind = "tabular"`` and its policies.

A tabular policy is a ``dtcc.policy/1`` file whose task kind is ``tabular``; what ``dtcc
evolve/test/compile/simplify`` do with one lives here, found through ``dtcc.kinds.registry``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from rich.console import Console
from rich.table import Table

from dtcc.errors import ConfigError
from dtcc.kinds.configured import Configured, configure_toml
from dtcc.kinds.registry import (
    Artifact,
    RunKind,
    RunRequest,
    SimplifyRequest,
    TestRequest,
    section,
    single_policy,
)

if TYPE_CHECKING:
    from dtcc.kinds.tabular.config import TabularConfig  # noqa: F401 (a string in a base class)
    from dtcc.kinds.tabular.finish import TabularOutcome
    from dtcc.run import Reporter, RunDir, RunOutcome

__all__ = ["KIND", "SCOPE", "TabularRun", "score_table"]

SCOPE = "every row of the table, training rows included"
"""What ``--data`` scores: a policy file does not record which rows its run held out."""


class TabularRun(Configured["TabularConfig"]):
    """A resolved tabular config, ready to run."""

    def search(self, run_dir: RunDir, *, resume: bool, force: bool,
               reporter: Reporter) -> RunOutcome[Any]:
        """The table search's generations (checkpoint and log only)."""
        from dtcc.kinds.tabular.run import search_tabular

        return search_tabular(self.config, run_dir, resume=resume, force=force,
                              reporter=reporter)

    def finish(self, outcome: RunOutcome[Any], command: str, console: Console) -> None:
        """Write the front, the best tree's files and scores; print them."""
        from dtcc.kinds.tabular.run import finish_tabular

        console.print(_summary(finish_tabular(self.config, outcome, command)))


def _configure(request: RunRequest) -> TabularRun:
    """The tabular TOML with the command line's ``[run]`` overrides."""
    from dtcc.kinds.tabular.config import load_tabular_config

    return TabularRun(*configure_toml(request, load_tabular_config, "tabular"))


def score_table(artifact: Artifact, data: Any) -> dict[str, Any]:
    """A tabular policy's scores on every row of ``data``; undefined scores are ``None``.

    An accuracy over no known labels is NaN, which is not JSON: it is reported as null.
    """
    from dtcc.kinds.tabular import score_policy
    from dtcc.policy import load

    scores = score_policy(load(artifact.path), data)
    clean = {k: None if isinstance(v, float) and not math.isfinite(v) else v
             for k, v in scores.items()}
    return {**clean, "scope": SCOPE}


def _test(artifact: Artifact, request: TestRequest) -> dict[str, Any]:
    """Score a tabular policy on a CSV table (``--data``): a table has no episodes."""
    from dtcc.kinds.policies import print_figures

    request.refuse("tabular policies", "baseline", "max_cycles", "max_steps", "noise",
                   "horizon", "plot", "regions", "inputs", "record", "force")
    if request.data is None:
        raise ConfigError("dtcc test", f"{artifact.path} is a tabular policy: give --data FILE")
    scores = score_table(artifact, request.data)
    primary = scores.get("accuracy", scores.get("mse"))
    summary = {"mean": primary, "std": None, "episodes": scores.get("rows"), "seed": None,
               **scores}
    print_figures(summary, f"{artifact.path.name} on {request.data.name}", request.as_json)
    return summary


def _render(artifact: Artifact, target: str, name: str) -> dict[str, str]:
    from dtcc.emit import render
    from dtcc.policy import load

    return render(load(artifact.path), target, name)


def _simplify(artifact: Artifact, request: SimplifyRequest) -> None:
    """The proven passes only (a table has no episodes to count visits in)."""
    from dtcc.kinds.reports import removals, simplify_report
    from dtcc.kinds.tabular.simplify import simplify_table
    from dtcc.policy import load

    if request.rounded:
        raise ConfigError("--round", "needs test episodes; tabular policies are not rounded")
    result = simplify_table(load(artifact.path), request.data)
    result.policy.save(request.out)
    console = Console()
    console.print(simplify_report(result))
    console.print(removals(result), soft_wrap=True)
    console.print(f"wrote {request.out}")


def _summary(outcome: TabularOutcome) -> Table:
    """The best tree's fold and test scores as one table."""
    best: dict[str, Any] = outcome.metrics["best"]
    table = Table(title=f"{outcome.metrics['task']}: best by {outcome.metrics['select']} "
                        f"({len(outcome.front)} trees on the front)")
    table.add_column("objective")
    table.add_column(f"training ({outcome.metrics['aggregate']} fold)", justify="right")
    table.add_column("test fold", justify="right")
    for name, value in best["train"].items():
        table.add_row(name, f"{value:.4g}", f"{best['test'][name]:.4g}")
    for name, value in best["test_table"].items():
        table.add_row(f"test {name}", "", f"{value:.4g}" if isinstance(value, float)
                      else str(value))
    table.add_row("complexity M (simplified)", "", f"{outcome.metrics['simplified_M']:.4g}")
    table.caption = f"run directory: {outcome.run_dir}"
    return table


KIND = RunKind(
    name="tabular",
    evolves="a classifier or regression tree on a CSV table (GE, best-wise or NSGA-II, "
            "chapter 7.2)",
    sections=("task", "grammar", "search", "fitness", "objectives", "run"),
    metrics=("accuracy", "balanced_accuracy", "mse", "rows", "scope"),
    targets=("python", "c", "markdown"),
    configure=_configure,
    claims=lambda artifact: section(artifact, "task", "kind") == "tabular",
    test=_test,
    render=_render,
    simplify=_simplify,
    review=single_policy,
)
