"""A tiny environment registered on import, for ``module:Env-vN`` task ids."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np


class ToyEnv(gymnasium.Env[np.ndarray, np.int64]):
    """Three bounded inputs, one unbounded; two actions; ends after ``limit`` steps."""

    def __init__(self) -> None:
        self.observation_space = gymnasium.spaces.Box(
            np.array([-1.0, 0.0, -np.inf], dtype=np.float32),
            np.array([1.0, 2.0, np.inf], dtype=np.float32),
        )
        self.action_space = gymnasium.spaces.Discrete(2)
        self._t = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._t = 0
        return self.np_random.uniform(-1, 1, 3).astype(np.float32), {}

    def step(self, action: np.int64) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        self._t += 1
        obs = np.array([0.5, 1.0, float(self._t)], dtype=np.float32)
        return obs, float(action), self._t >= 5, False, {}


gymnasium.register("DtccToy-v0", entry_point="tests.tasks.toy_env:ToyEnv", max_episode_steps=50)


class GridEnv(gymnasium.Env[np.int64, np.int64]):
    """A Discrete observation space, which dtcc's trees cannot read."""

    def __init__(self) -> None:
        self.observation_space = gymnasium.spaces.Discrete(4)
        self.action_space = gymnasium.spaces.Discrete(2)


gymnasium.register("DtccGrid-v0", entry_point="tests.tasks.toy_env:GridEnv")
