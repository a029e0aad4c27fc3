"""Task specs: gymnasium environments with names, units, bounds and feature stages."""

from dtcc.tasks.features import ObservationMap, feature_stage, minmax_bounds, program_inputs
from dtcc.tasks.spec import BUILTIN_TASKS, TaskSpec, get_task

__all__ = [
    "BUILTIN_TASKS",
    "ObservationMap",
    "TaskSpec",
    "feature_stage",
    "get_task",
    "minmax_bounds",
    "program_inputs",
]
