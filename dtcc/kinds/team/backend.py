"""Which engine plays a team's episodes: magent2 through PettingZoo, or the native one.

The two give the same numbers (``tests/kinds/team/test_native_backend.py``); ``auto`` takes
the native engine wherever it plays the task (Battlefield with the thesis' arguments) and
numba is installed. Kept apart from both evaluators so neither imports the other.
"""

from __future__ import annotations

import importlib.util
from typing import Literal

from dtcc.errors import ConfigError
from dtcc.kinds.team.config import BACKENDS
from dtcc.kinds.team.evaluate import TeamEvaluator
from dtcc.kinds.team.iql import IQLParams
from dtcc.kinds.team.native.rules import native_supported
from dtcc.tasks.battlefield import MultiAgentTask, get_task

__all__ = ["factory", "native_supported", "resolve_backend"]


def resolve_backend(backend: str, task: MultiAgentTask) -> Literal["native", "pettingzoo"]:
    """The backend a team run (or test) uses: ``auto`` is native where it can be.

    Raises:
        ConfigError: An unknown name, or ``native`` for another task or without numba.
    """
    if backend not in BACKENDS:
        raise ConfigError("fitness.backend", f"must be one of {', '.join(BACKENDS)}, "
                                             f"got {backend!r}")
    numba = importlib.util.find_spec("numba") is not None
    if backend == "pettingzoo" or (backend == "auto" and not (native_supported(task)
                                                               and numba)):
        return "pettingzoo"
    if not native_supported(task):
        raise ConfigError("fitness.backend", f"'native' plays only Battlefield with the "
                          f"thesis' arguments, not {task.id}; use 'auto' or 'pettingzoo'")
    if not numba:
        raise ConfigError("fitness.backend", "'native' needs numba: pip install "
                                             "\"dtcc[marl]\" (or use 'auto' or 'pettingzoo')")
    return "native"


def factory(task_id: str, max_cycles: int, params: IQLParams,
            backend: str = "auto") -> TeamEvaluator:
    """What each worker process builds (``make_executor``'s factory), of either backend."""
    if resolve_backend(backend, get_task(task_id, max_cycles)) == "pettingzoo":
        return TeamEvaluator(task_id, max_cycles, params)
    from dtcc.kinds.team.native.evaluate import NativeTeamEvaluator  # imports numba

    return NativeTeamEvaluator(task_id, max_cycles, params)


