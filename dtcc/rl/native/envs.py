"""CartPole-v1, MountainCar-v0, Acrobot-v1 and MountainCarContinuous-v0 for numba.

Each step is gymnasium 1.x's own (``gymnasium/envs/classic_control``), transcribed with its
operation order and number types kept: float64 state, float32 observations, Python's
``min``/``max`` argument rules for clamps, and MountainCarContinuous' float32 state, whose
``3 * position`` gymnasium computes in float32 (NumPy 2 keeps the scalar's type). No
``fastmath``: LLVM may not reassociate anything. ``tests/rl/native`` replays recorded action
sequences through gymnasium's environments and these functions and compares every
observation, reward and flag bit for bit, so a change on either side fails a test.

A state is a ``float64[4]`` array; MountainCarContinuous keeps in ``state[2]`` whether its
state has been rounded to float32 yet (gymnasium's reset leaves it float64 until the first
step). ``step`` writes the observation as doubles (float32 values, widened exactly).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from dtcc.jit import njit
from dtcc.rl.native.rng import next_double, seed_integer
from dtcc.rl.native.tasks import ACROBOT, CARTPOLE, MOUNTAINCAR, N_OBS

__all__ = ["first_observations", "push_cost", "reset_state", "reset_states", "step"]

# CartPoleEnv.__init__, computed as gymnasium computes them.
_CP_MASSPOLE = 0.1
_CP_TOTAL = 0.1 + 1.0
_CP_LENGTH = 0.5
_CP_PML = 0.1 * 0.5
_CP_THETA = 12 * 2 * math.pi / 360
_CP_LOW, _CP_RANGE = -0.05, 0.05 - (-0.05)
# MountainCar(Continuous): reset range, limits.
_MC_LOW, _MC_RANGE = -0.6, -0.4 - (-0.6)
# AcrobotEnv class constants (book dynamics, no torque noise).
_AC_LOW, _AC_RANGE = -0.1, 0.1 - (-0.1)
_AC_VEL1, _AC_VEL2 = 4 * np.pi, 9 * np.pi
_AC_DT = 0.2 - 0
_AC_DT2 = _AC_DT / 2.0
_AC_DT6 = _AC_DT / 6.0
_PI = np.pi
_TWO_PI = np.pi - (-np.pi)


def push_cost(push: float) -> float:
    """MountainCarContinuous' action cost, ``math.pow(a, 2) * 0.1`` exactly as gymnasium."""
    return math.pow(push, 2) * 0.1


@intrinsic
def libm_pow(typingctx: Any, x: Any, y: Any) -> Any:
    """The C library's ``pow``, called as is: numpy's ``x ** 2`` and ``math.pow`` use it.

    LLVM rewrites ``pow(x, 2.0)`` as ``x * x``, assuming ``pow`` rounds correctly; glibc's
    does not always (about 1 square in 1 000 differs in the last bit). The exponent passes
    through an empty inline-assembly statement, which LLVM cannot see through, so the
    call stays a call to libm.
    """
    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        double = ir.DoubleType()
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(
            double, [double, double]), "pow")
        opaque = ir.InlineAsm(ir.FunctionType(double, [double]), "", "=x,0")
        return builder.call(fn, [args[0], builder.call(opaque, [args[1]])])

    return types.float64(types.float64, types.float64), codegen


@njit(cache=True, inline="always")
def reset_state(env: int, seed: Any, work: Any, rng: Any, state: Any) -> None:
    """``env.reset(seed=seed)``'s initial state, drawn from the seed's own PCG64 stream.

    ``work`` (uint64[14]) and ``rng`` (uint64[4]) are scratch, so a reset allocates nothing.
    """
    seed_integer(seed, work, rng)
    for i in range(4):
        state[i] = 0.0
    if env == CARTPOLE:
        for i in range(4):
            state[i] = _CP_LOW + _CP_RANGE * next_double(rng)
    elif env == ACROBOT:
        for i in range(4):
            state[i] = np.float64(np.float32(_AC_LOW + _AC_RANGE * next_double(rng)))
    else:
        state[0] = _MC_LOW + _MC_RANGE * next_double(rng)


@njit(cache=True)
def reset_states(env: int, seeds: Any) -> Any:
    """Initial states of a batch of episodes, one row per reset seed."""
    out = np.zeros((seeds.size, 4))
    work, rng = np.zeros(14, dtype=np.uint64), np.zeros(4, dtype=np.uint64)
    for k in range(seeds.size):
        reset_state(env, seeds[k], work, rng, out[k])
    return out


def first_observations(env: int, states: np.ndarray[Any, Any]) -> np.ndarray[Any, Any]:
    """The observations ``reset`` returns for these initial states, as doubles.

    Computed with numpy, not numba: Acrobot observes ``cos``/``sin`` of its float32 reset
    state, which numpy evaluates with its own float32 routines (they differ from libm's
    ``cosf`` in the last bit), and only numpy reproduces numpy.
    """
    if env == ACROBOT:
        s = states[:, :4].astype(np.float32)
        cols = [np.cos(s[:, 0]), np.sin(s[:, 0]), np.cos(s[:, 1]), np.sin(s[:, 1]),
                s[:, 2], s[:, 3]]
        return np.stack(cols, axis=1).astype(np.float32).astype(np.float64)
    width = N_OBS[env]
    return states[:, :width].astype(np.float32).astype(np.float64)


@njit(cache=True, inline="always")
def _clamp(x: float, low: float, high: float) -> float:
    """``min(max(x, low), high)`` with Python's rules (the first argument wins ties)."""
    if low > x:
        x = low
    if high < x:
        x = high
    return x


@njit(cache=True, inline="always")
def _cartpole(state: Any, action: int, obs: Any) -> tuple[float, bool]:
    x, x_dot, theta, theta_dot = state[0], state[1], state[2], state[3]
    force = 10.0 if action == 1 else -10.0
    costheta, sintheta = math.cos(theta), math.sin(theta)
    temp = (force + _CP_PML * (theta_dot * theta_dot) * sintheta) / _CP_TOTAL
    thetaacc = (9.8 * sintheta - costheta * temp) / (
        _CP_LENGTH * (4.0 / 3.0 - _CP_MASSPOLE * (costheta * costheta) / _CP_TOTAL))
    xacc = temp - _CP_PML * thetaacc * costheta / _CP_TOTAL
    state[0] = x + 0.02 * x_dot
    state[1] = x_dot + 0.02 * xacc
    state[2] = theta + 0.02 * theta_dot
    state[3] = theta_dot + 0.02 * thetaacc
    for i in range(4):
        obs[i] = np.float64(np.float32(state[i]))
    x, theta = state[0], state[2]
    done = x < -2.4 or x > 2.4 or theta < -_CP_THETA or theta > _CP_THETA
    return 1.0, done


@njit(cache=True, inline="always")
def _mountaincar(state: Any, action: int, obs: Any) -> tuple[float, bool]:
    position, velocity = state[0], state[1]
    velocity += (action - 1) * 0.001 + math.cos(3 * position) * (-0.0025)
    velocity = _clamp(velocity, -0.07, 0.07)  # np.clip: same on non-NaN doubles
    position += velocity
    position = _clamp(position, -1.2, 0.6)
    if position == -1.2 and velocity < 0:
        velocity = 0.0
    state[0], state[1] = position, velocity
    obs[0], obs[1] = np.float64(np.float32(position)), np.float64(np.float32(velocity))
    return -1.0, position >= 0.5 and velocity >= 0.0


# MountainCarContinuous mixes three number types, and NumPy 2 (NEP 50) lets each decide the
# precision of an operation: a numpy float32 meets a Python float in float32 (the Python
# float is rounded first, also in comparisons), a numpy float64 wins over both, and two
# Python floats stay doubles. Its state is float32 after the first step and its clamps
# assign Python floats, so each value below carries its type.
_F64, _F32, _PY = 0, 1, 2


@njit(cache=True, inline="always")
def _add(x: float, tx: int, y: float, ty: int) -> tuple[float, int]:
    if tx == _F64 or ty == _F64:
        return x + y, _F64
    if tx == _PY and ty == _PY:
        return x + y, _PY
    return np.float64(np.float32(x) + np.float32(y)), _F32


@njit(cache=True, inline="always")
def _above(x: float, tx: int, c: float) -> bool:
    return bool(np.float32(x) > np.float32(c)) if tx == _F32 else x > c


@njit(cache=True, inline="always")
def _below(x: float, tx: int, c: float) -> bool:
    return bool(np.float32(x) < np.float32(c)) if tx == _F32 else x < c


@njit(cache=True, inline="always")
def _at_least(x: float, tx: int, c: float) -> bool:
    return bool(np.float32(x) >= np.float32(c)) if tx == _F32 else x >= c


@njit(cache=True, inline="always")
def _equal(x: float, tx: int, c: float) -> bool:
    return bool(np.float32(x) == np.float32(c)) if tx == _F32 else x == c


@njit(cache=True, inline="always")
def _mountaincar_continuous(state: Any, push: float, cost: float, obs: Any
                            ) -> tuple[float, bool]:
    kind = _F32 if state[2] != 0.0 else _F64
    position, tp, velocity, tv = state[0], kind, state[1], kind
    force, tf = (-1.0, _PY) if -1.0 > push else (push, _F64)
    if 1.0 < force:
        force, tf = 1.0, _PY
    if tp == _F32:
        angle = np.float64(np.float32(3.0) * np.float32(position))
    else:
        angle = 3.0 * position
    velocity, tv = _add(velocity, tv, force * 0.0015 - 0.0025 * math.cos(angle), tf)
    if _above(velocity, tv, 0.07):
        velocity, tv = 0.07, _PY
    if _below(velocity, tv, -0.07):
        velocity, tv = -0.07, _PY
    position, tp = _add(position, tp, velocity, tv)
    if _above(position, tp, 0.6):
        position, tp = 0.6, _PY
    if _below(position, tp, -1.2):
        position, tp = -1.2, _PY
    if _equal(position, tp, -1.2) and velocity < 0:
        velocity, tv = 0.0, _PY
    done = _at_least(position, tp, 0.45) and velocity >= 0.0
    reward = (100.0 if done else 0.0) - cost
    state[0], state[1] = np.float64(np.float32(position)), np.float64(np.float32(velocity))
    state[2] = 1.0
    obs[0], obs[1] = state[0], state[1]
    return reward, done


@njit(cache=True, inline="always")
def _acrobot_derivs(t1: float, t2: float, d1_: float, d2_: float, a: float
                    ) -> tuple[float, float, float, float]:
    """``AcrobotEnv._dsdt`` (book dynamics, unit masses and lengths, g = 9.8).

    Its ``dtheta ** 2`` and ``d2 ** 2`` are numpy float64 powers, which call libm's ``pow``.
    """
    d1 = 1.0 * 0.25 + 1.0 * (1.0 + 0.25 + 1.0 * math.cos(t2)) + 1.0 + 1.0
    d2 = 1.0 * (0.25 + 0.5 * math.cos(t2)) + 1.0
    phi2 = 0.5 * 9.8 * math.cos(t1 + t2 - _PI / 2.0)
    phi1 = (-0.5 * libm_pow(d2_, 2.0) * math.sin(t2) - 1.0 * d2_ * d1_ * math.sin(t2)
            + 1.5 * 9.8 * math.cos(t1 - _PI / 2) + phi2)
    dd2 = (a + d2 / d1 * phi1 - 0.5 * libm_pow(d1_, 2.0) * math.sin(t2) - phi2) / (
        1.0 * 0.25 + 1.0 - libm_pow(d2, 2.0) / d1)
    dd1 = -(d2 * dd2 + phi1) / d1
    return d1_, d2_, dd1, dd2


@njit(cache=True, inline="always")
def _wrap(x: float) -> float:
    while x > _PI:
        x = x - _TWO_PI
    while x < -_PI:
        x = x + _TWO_PI
    return x


@njit(cache=True, inline="always")
def _acrobot(state: Any, action: int, obs: Any) -> tuple[float, bool]:
    torque = -1.0 if action == 0 else (0.0 if action == 1 else 1.0)
    y0, y1, y2, y3 = state[0], state[1], state[2], state[3]
    k1 = _acrobot_derivs(y0, y1, y2, y3, torque)
    k2 = _acrobot_derivs(y0 + _AC_DT2 * k1[0], y1 + _AC_DT2 * k1[1],
                         y2 + _AC_DT2 * k1[2], y3 + _AC_DT2 * k1[3], torque)
    k3 = _acrobot_derivs(y0 + _AC_DT2 * k2[0], y1 + _AC_DT2 * k2[1],
                         y2 + _AC_DT2 * k2[2], y3 + _AC_DT2 * k2[3], torque)
    k4 = _acrobot_derivs(y0 + _AC_DT * k3[0], y1 + _AC_DT * k3[1],
                         y2 + _AC_DT * k3[2], y3 + _AC_DT * k3[3], torque)
    state[0] = y0 + _AC_DT6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
    state[1] = y1 + _AC_DT6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    state[2] = y2 + _AC_DT6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
    state[3] = y3 + _AC_DT6 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3])
    state[0], state[1] = _wrap(state[0]), _wrap(state[1])
    state[2] = _clamp(state[2], -_AC_VEL1, _AC_VEL1)
    state[3] = _clamp(state[3], -_AC_VEL2, _AC_VEL2)
    s0, s1 = state[0], state[1]
    obs[0], obs[1] = np.float64(np.float32(math.cos(s0))), np.float64(np.float32(math.sin(s0)))
    obs[2], obs[3] = np.float64(np.float32(math.cos(s1))), np.float64(np.float32(math.sin(s1)))
    obs[4], obs[5] = np.float64(np.float32(state[2])), np.float64(np.float32(state[3]))
    done = -math.cos(s0) - math.cos(s1 + s0) > 1.0
    return (0.0 if done else -1.0), done


@njit(cache=True, inline="always")
def step(env: int, state: Any, action: int, push: float, cost: float, obs: Any
         ) -> tuple[float, bool]:
    """One environment step: ``action`` for discrete tasks, ``push`` for the continuous one.

    ``cost`` is the continuous task's action cost ``push_cost(push)``, computed by the
    caller once per action (LLVM would turn ``pow(x, 2)`` into ``x * x``, which differs from
    libm's ``pow`` in the last bit). Returns the reward and ``terminated`` (the time limit
    is the caller's).
    """
    if env == CARTPOLE:
        return _cartpole(state, action, obs)
    if env == MOUNTAINCAR:
        return _mountaincar(state, action, obs)
    if env == ACROBOT:
        return _acrobot(state, action, obs)
    return _mountaincar_continuous(state, push, cost, obs)
