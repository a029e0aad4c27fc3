"""Supervised decision trees on tables (thesis chapter 7.2).

GE over a grammar, k-fold worst-case fitness, single-objective best-wise or multi-objective
NSGA-II search, and the best tree compiled like any policy.

Entry points: ``evolve_tabular`` (a whole run into a run directory), ``load_tabular_config``
(the ``[task] kind = "tabular"`` TOML), ``score_policy`` (a policy's scores on a CSV table,
what ``dtcc test POLICY --data FILE`` reports).
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["TabularConfig", "TabularOutcome", "evolve_tabular", "load_tabular_config",
           "score_policy"]

_WHERE = {"score_policy": "build", "TabularConfig": "config", "load_tabular_config": "config",
          "TabularOutcome": "finish", "evolve_tabular": "run"}
"""Where each public name lives: loaded on first use, so that finding the kind of a file
(``dtcc.kinds.tabular.kind``) does not import the search, its figures and matplotlib."""


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
