"""How a simplification reads in a terminal: the before/after table and what was removed.

Shared by every kind whose policies are simplified (gymnasium and tabular) and by the
gymnasium run's summary, so it sits apart from both.
"""

from __future__ import annotations

from typing import Any

from rich.table import Table

__all__ = ["removals", "simplify_report"]


def _cell(value: float | int | None) -> str:
    if value is None:
        return "—"
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def simplify_report(result: Any) -> Table:
    """The before/after table of a ``dtcc.passes.simplify.Simplified``."""
    table = Table(title="simplification")
    table.add_column("")
    for name in ("splits", "leaves", "depth", "M", "test mean"):
        table.add_column(name, justify="right")
    for label, f in (("before", result.before), ("after", result.after)):
        table.add_row(label, *(_cell(v) for v in (f.splits, f.leaves, f.depth,
                                                   f.complexity_M, f.test_mean)))
    return table


def removals(result: Any) -> str:
    """Which removals rest on a proof and which only on the test episodes."""
    return (f"splits removed: {result.proven_removed} proven (algebra, deadcode, merge), "
            f"{result.empirical_removed} empirical (never visited in the test episodes)")
