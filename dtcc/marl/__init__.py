"""Multi-agent teams on PettingZoo (thesis chapter 6): tasks, features, IQL leaves, runs.

Battlefield's 34-feature stage (:mod:`dtcc.marl.features`), the task spec
(:mod:`dtcc.marl.task`), independent Q-learning leaves (:mod:`dtcc.marl.iql`), team
evaluation (:mod:`dtcc.marl.evaluate`) and the co-evolution / single-tree runs
(:mod:`dtcc.marl.loop`), the team file (:mod:`dtcc.marl.team`) and its emitters.
Submodules are imported on demand: the run parts need the run machinery.
"""

from dtcc.marl.features import FEATURES, N_FEATURES, battlefield_features, reference_features
from dtcc.marl.task import ACTIONS, BATTLEFIELD, MultiAgentTask, get_task

__all__ = ["ACTIONS", "BATTLEFIELD", "FEATURES", "N_FEATURES", "MultiAgentTask",
           "battlefield_features", "get_task", "reference_features"]
