"""Which tasks the native kernels implement (importable without numba)."""

from __future__ import annotations

from typing import Final

from dtcc.ir.program import Features
from dtcc.tasks import TaskSpec

__all__ = ["ACROBOT", "CARTPOLE", "ENV_CODES", "MOUNTAINCAR", "MOUNTAINCAR_CONTINUOUS",
           "N_OBS", "native_code"]

CARTPOLE: Final = 0
MOUNTAINCAR: Final = 1
ACROBOT: Final = 2
MOUNTAINCAR_CONTINUOUS: Final = 3
ENV_CODES: Final = {"CartPole-v1": CARTPOLE, "MountainCar-v0": MOUNTAINCAR,
                    "Acrobot-v1": ACROBOT, "MountainCarContinuous-v0": MOUNTAINCAR_CONTINUOUS}
"""Tasks with a native implementation (their default ``gymnasium.make`` arguments only)."""
N_OBS: Final = {CARTPOLE: 4, MOUNTAINCAR: 2, ACROBOT: 6, MOUNTAINCAR_CONTINUOUS: 2}
_STAGES: Final = ("identity", "minmax")


def native_code(task: TaskSpec, features: Features | None) -> int | None:
    """The kernels' code for a task and feature stage, or None if they have no native form.

    Only the registered ids with gymnasium's default arguments and time limits qualify: a
    changed ``gymnasium.make`` keyword or a custom limit would be different dynamics.
    """
    kind = "identity" if features is None else features.kind
    if task.env_kwargs or kind not in _STAGES or task.kind != "gymnasium":
        return None
    code = ENV_CODES.get(task.id)
    limits = {CARTPOLE: 500, MOUNTAINCAR: 200, ACROBOT: 500, MOUNTAINCAR_CONTINUOUS: 999}
    if code is None or task.max_episode_steps != limits[code]:
        return None
    return code
