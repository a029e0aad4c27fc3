"""Supervised decision trees on tables (thesis chapter 7.2).

GE over a grammar, k-fold worst-case fitness, single-objective best-wise or multi-objective
NSGA-II search, and the best tree compiled like any policy.

Entry points: ``evolve_tabular`` (a whole run into a run directory), ``load_tabular_config``
(the ``[task] kind = "tabular"`` TOML), ``score_policy`` (a policy's scores on a CSV table,
what ``dtcc test POLICY --data FILE`` reports).
"""

from dtcc.kinds.tabular.build import score_policy
from dtcc.kinds.tabular.config import TabularConfig, load_tabular_config
from dtcc.kinds.tabular.finish import TabularOutcome
from dtcc.kinds.tabular.run import evolve_tabular

__all__ = ["TabularConfig", "TabularOutcome", "evolve_tabular", "load_tabular_config",
           "score_policy"]
