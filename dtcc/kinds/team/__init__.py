"""Multi-agent teams on PettingZoo (thesis chapter 6): tasks, features, IQL leaves, runs.

Battlefield's 34-feature stage (:mod:`dtcc.tasks.battlefield_features`), the task spec
(:mod:`dtcc.tasks.battlefield`), independent Q-learning leaves (:mod:`dtcc.kinds.team.iql`), team
evaluation (:mod:`dtcc.kinds.team.evaluate`) and the co-evolution / single-tree runs
(:mod:`dtcc.kinds.team.loop`), the team file (:mod:`dtcc.kinds.team.team`) and its emitters.
Submodules are imported on demand: the run parts need the run machinery.
"""

from dtcc.tasks.battlefield import ACTIONS, BATTLEFIELD, MultiAgentTask, get_task
from dtcc.tasks.battlefield_features import (
           FEATURES,
           N_FEATURES,
           battlefield_features,
           reference_features,
)

__all__ = ["ACTIONS", "BATTLEFIELD", "FEATURES", "N_FEATURES", "MultiAgentTask",
           "battlefield_features", "get_task", "reference_features"]
