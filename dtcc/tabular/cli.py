"""What ``dtcc evolve`` calls for tables; the CLI stays a thin layer.

``dtcc evolve`` imports this module only for ``[task] kind = "tabular"``; ``evolve_command``
runs with progress on stderr and prints the outcome as a table (``dtcc test --data`` lives in
``dtcc.commands.test``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from dtcc.run.progress import ConsoleReporter
from dtcc.tabular.finish import TabularOutcome
from dtcc.tabular.run import evolve_tabular, resolve_config

__all__ = ["evolve_command"]


def evolve_command(config: str | Path, out: str | Path | None = None, *, resume: bool = False,
                   force: bool = False, workers: int | None = None, seed: int | None = None,
                   generations: int | None = None, command: str = "",
                   console: Console | None = None) -> TabularOutcome:
    """Run ``evolve_tabular`` with progress on stderr, then print the best tree's scores."""
    console = console or Console()
    resolved = resolve_config(config, seed, workers, generations)
    reporter = ConsoleReporter(Console(stderr=True, quiet=console.quiet))
    outcome = evolve_tabular(resolved, out, resume=resume, force=force, reporter=reporter,
                             command=command)
    console.print(_summary(outcome))
    return outcome


def _summary(outcome: TabularOutcome) -> Table:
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
