"""The native dynamics are gymnasium's, bit for bit, on recorded action sequences.

Each test drives gymnasium's own environment (``gymnasium.make``, the version installed)
and the native step side by side from the same reset seed, and compares every observation
(as float32 bit patterns), reward and termination flag; so a change in gymnasium's dynamics
fails here, not silently in a run.
"""

from __future__ import annotations

from collections.abc import Callable

import gymnasium
import numpy as np
import pytest

from dtcc.rl.native.envs import first_observations, push_cost, reset_states, step
from dtcc.rl.native.tasks import ACROBOT, CARTPOLE, MOUNTAINCAR, MOUNTAINCAR_CONTINUOUS, N_OBS

Policy = Callable[[np.ndarray, np.random.Generator], float]  # type: ignore[type-arg]


def _bits(values: np.ndarray) -> list[int]:  # type: ignore[type-arg]
    return np.asarray(values, dtype=np.float32).view(np.uint32).tolist()


def _replay(env_id: str, code: int, episodes: int, choose: Policy, continuous: bool) -> int:
    """Steps compared; asserts on the first difference."""
    env = gymnasium.make(env_id, disable_env_checker=True)
    rng = np.random.default_rng(11)
    compared = 0
    for _ in range(episodes):
        seed = int(rng.integers(0, 2**63))
        obs, _ = env.reset(seed=seed)
        state = reset_states(code, np.array([seed], dtype=np.uint64))[0].copy()
        assert _bits(first_observations(code, state[None, :])[0]) == _bits(obs)
        native = np.zeros(N_OBS[code])
        while True:
            choice = choose(obs, rng)
            if continuous:
                obs, reward, terminated, truncated, _ = env.step(np.array([choice]))
                got = step(code, state, 0, choice, push_cost(choice), native)
            else:
                obs, reward, terminated, truncated, _ = env.step(int(choice))
                got = step(code, state, int(choice), 0.0, 0.0, native)
            compared += 1
            assert _bits(native) == _bits(obs), (env_id, compared)
            assert got == (reward, terminated), (env_id, compared)
            if terminated or truncated:
                break
    env.close()
    return compared


def _random(n: int) -> Policy:
    return lambda obs, rng: float(rng.integers(n))


def _energy(obs: np.ndarray, rng: np.random.Generator) -> float:  # type: ignore[type-arg]
    """MountainCar's pump-with-the-velocity rule (reaches the goal), ε-random."""
    return float(rng.integers(3)) if rng.random() < 0.2 else (2.0 if obs[1] >= 0 else 0.0)


def test_cartpole_matches_gymnasium() -> None:
    assert _replay("CartPole-v1", CARTPOLE, 300, _random(2), False) > 5000


def test_mountaincar_matches_gymnasium_including_the_goal_and_the_wall() -> None:
    assert _replay("MountainCar-v0", MOUNTAINCAR, 40, _energy, False) > 4000
    assert _replay("MountainCar-v0", MOUNTAINCAR, 10, _random(3), False) == 2000


def test_acrobot_matches_gymnasium() -> None:
    assert _replay("Acrobot-v1", ACROBOT, 6, _random(3), False) == 3000


@pytest.mark.parametrize("scale", [0.3, 1.5, 40.0])
def test_mountaincar_continuous_matches_gymnasium(scale: float) -> None:
    """Pushes inside and beyond [-1, 1] (NumPy 2 keeps float32 where gymnasium clips)."""
    def push(obs: np.ndarray, rng: np.random.Generator) -> float:  # type: ignore[type-arg]
        pump = 1.0 if obs[1] >= 0 else -1.0
        return float(pump * abs(rng.normal(0.5, scale)))
    assert _replay("MountainCarContinuous-v0", MOUNTAINCAR_CONTINUOUS, 8, push, True) > 800
