"""Task specifications: what a gymnasium environment's numbers mean, and how to make it.

A ``TaskSpec`` is the one place that knows an environment's input names, the words a reviewer
reads ("pole angle θ"), units, bounds and action names. The IR only ever sees its
``Signature``; emitters see its ``InputSpec`` tuple; the RL layer calls ``make``.

``InputSpec`` bounds are the observation space's own, which gymnasium does not enforce
(LunarLander reaches p_y = 20.8 against 2.5), so proofs use ``TaskSpec.enforced`` instead:
a bound only where the dynamics keep every observation inside it, rounded outward to the
float32 the environment returns (MountainCar's -1.2 clip arrives as -1.2000000476837158),
and ±FLT_MAX for other components of a float32 observation. The thesis (chapter 3.2,
Tables 3.1–3.3) also gives working ranges for inputs the space leaves unbounded, e.g.
CartPole's velocities; those are kept separately as ``scales``, used only for min-max
normalisation.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import gymnasium
import numpy as np

from dtcc.errors import DtccError
from dtcc.ir.program import InputSpec, OutputKind, Signature
from dtcc.tasks.imports import check_import

__all__ = ["BUILTIN_TASKS", "TaskSpec", "get_task"]

Kwargs = tuple[tuple[str, Any], ...]


@dataclass(frozen=True, slots=True)
class TaskSpec:
    """A gymnasium task as dtcc sees it.

    Attributes:
        id: The gymnasium id passed to ``gymnasium.make`` (may be ``module:Env-vN``).
        inputs: One ``InputSpec`` per observation component, in observation order.
        actions: Names of the discrete actions, or of the continuous action components.
        output_kind: ``discrete`` for Q-learning leaves, ``continuous`` for chapter 4.
        solve_threshold: Mean return at or above which the task counts as solved.
        max_episode_steps: The TimeLimit of one episode (``None`` if the env has none).
        scales: ``(low, high)`` per input for min-max normalisation: the thesis' working
            ranges where it gives them, else the bounds (possibly infinite).
        env_kwargs: Extra keyword arguments for ``gymnasium.make`` (e.g. ``continuous``).
        kind: Always ``gymnasium`` here; other task families use other kinds.
        action_bounds: ``(low, high)`` per continuous action component (the action Box's
            own bounds), what the co-evolved action sets are clipped to; empty if discrete.
        action_units: The unit of each continuous action component ("" if dimensionless).
        enforced: ``(low, high)`` per input that every observation the policy is asked
            about really lies in (see the module docstring); default: unbounded.
    """

    id: str
    inputs: tuple[InputSpec, ...]
    actions: tuple[str, ...]
    output_kind: OutputKind = "discrete"
    solve_threshold: float = math.inf
    max_episode_steps: int | None = None
    scales: tuple[tuple[float, float], ...] = ()
    env_kwargs: Kwargs = field(default=())
    kind: str = "gymnasium"
    action_bounds: tuple[tuple[float, float], ...] = ()
    action_units: tuple[str, ...] = ()
    enforced: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        for spec in self.inputs:
            if not spec.name.isidentifier():
                raise DtccError(f"task {self.id}", f"input name {spec.name!r} is not an identifier")
        if len({spec.name for spec in self.inputs}) != len(self.inputs):
            raise DtccError(f"task {self.id}", "input names are not unique")
        if not self.scales:
            object.__setattr__(self, "scales", tuple((i.low, i.high) for i in self.inputs))
        if not self.enforced:
            object.__setattr__(self, "enforced", ((-_INF, _INF),) * len(self.inputs))
        if len(self.enforced) != len(self.inputs):
            raise DtccError(f"task {self.id}", "one (low, high) enforced bound per input")
        if len(self.scales) != len(self.inputs):
            raise DtccError(f"task {self.id}", "one (low, high) scale per input is required")
        if self.output_kind == "continuous":
            self._check_continuous()

    def _check_continuous(self) -> None:
        """Continuous tasks need finite bounds per component: UMDA_c clips to them."""
        if not self.action_bounds:
            raise DtccError(f"task {self.id}", "a continuous task needs action_bounds")
        if len(self.action_bounds) != len(self.actions):
            raise DtccError(f"task {self.id}", "one (low, high) action bound per component")
        for low, high in self.action_bounds:
            if not (math.isfinite(low) and math.isfinite(high) and low <= high):
                raise DtccError(f"task {self.id}", f"action bounds [{low}, {high}] must be "
                                "finite and ordered")
        if not self.action_units:
            object.__setattr__(self, "action_units", ("",) * len(self.actions))
        if len(self.action_units) != len(self.actions):
            raise DtccError(f"task {self.id}", "one unit per action component is required")

    @property
    def n_inputs(self) -> int:
        """Number of observation components."""
        return len(self.inputs)

    @property
    def n_actions(self) -> int:
        """Number of discrete actions (or continuous action components)."""
        return len(self.actions)

    @property
    def signature(self) -> Signature:
        """The view the parser and type checker need: input names and output kind/count."""
        return Signature(tuple(i.name for i in self.inputs), self.output_kind, self.n_actions)

    def make(self, render_mode: str | None = None) -> gymnasium.Env[Any, Any]:
        """Build the environment, keeping its TimeLimit but without the passive env checker.

        The checker only validates the environment's own API on the first steps; dtcc builds
        many environments of well-known ids, so it is skipped for speed (ordering and time
        limits are kept, so episode semantics are exactly gymnasium's).
        """
        kwargs = dict(self.env_kwargs)
        if render_mode is not None:
            kwargs["render_mode"] = render_mode
        return gymnasium.make(self.id, disable_env_checker=True, **kwargs)


def _inputs(rows: list[tuple[str, str, str, float, float]]) -> tuple[InputSpec, ...]:
    return tuple(InputSpec(n, label, unit, low, high) for n, label, unit, low, high in rows)


_INF = math.inf
_FLT_MAX = float(np.finfo(np.float32).max)


def _f32(value: float, up: bool) -> float:
    """``value`` rounded outward to the nearest float32 at or beyond it."""
    near = float(np.float32(value))
    if (near < value) if up else (near > value):
        near = float(np.nextafter(np.float32(near), np.float32(_INF if up else -_INF)))
    return near


def _outward(low: float, high: float) -> tuple[float, float]:
    return _f32(low, up=False), _f32(high, up=True)


_FREE32 = (-_FLT_MAX, _FLT_MAX)
# CartPole ends an episode once |x| > 2.4 or |θ| > 0.2095 (float64 state); one Euler step of
# 0.02 s from inside cannot reach the space's 4.8 m or 0.419 rad (that would take |v| > 120
# m/s or |ω| > 10 rad/s, beyond what the force and gravity build up there), so the space's
# bounds hold for every observation, terminal ones included, once rounded to float32.
_CARTPOLE_ENFORCED = (_outward(-4.8, 4.8), _FREE32, _outward(-0.41887903, 0.41887903), _FREE32)
# MountainCar clips position to [-1.2, 0.6] and velocity to ±0.07 in float64 every step.
_MOUNTAINCAR_ENFORCED = (_outward(-1.2, 0.6), _outward(-0.07, 0.07))
# LunarLander enforces nothing but the legs' contact flags (exactly 0.0 or 1.0).
_LANDER_ENFORCED = (_FREE32,) * 6 + ((0.0, 1.0), (0.0, 1.0))
_CARTPOLE = TaskSpec(
    id="CartPole-v1",
    inputs=_inputs([
        ("x", "cart position x", "m", -4.8, 4.8),
        ("v", "cart velocity v", "m/s", -_INF, _INF),
        ("theta", "pole angle θ", "rad", -0.41887903, 0.41887903),
        ("omega", "pole angular velocity ω", "rad/s", -_INF, _INF),
    ]),
    actions=("push_left", "push_right"),
    solve_threshold=475.0,
    max_episode_steps=500,
    # Table 3.1: const_x [-4.8, 4.8), const_v [-5, 5), const_θ ±0.418, const_ω ±0.836.
    scales=((-4.8, 4.8), (-5.0, 5.0), (-0.418, 0.418), (-0.836, 0.836)),
    enforced=_CARTPOLE_ENFORCED,
)
_MOUNTAINCAR_INPUTS = _inputs([
    ("position", "car position x", "m", -1.2, 0.6),
    ("velocity", "car velocity v", "m/s", -0.07, 0.07),
])
_MOUNTAINCAR = TaskSpec(
    id="MountainCar-v0", inputs=_MOUNTAINCAR_INPUTS, actions=("left", "none", "right"),
    solve_threshold=-110.0, max_episode_steps=200, enforced=_MOUNTAINCAR_ENFORCED,
)
# Actions are the environment's normalised commands in [-1, 1] (dimensionless): the car's
# force is action · 0.0015, the lander's engines throttle by them (chapter 4.3.3).
_MOUNTAINCAR_CONT = TaskSpec(
    id="MountainCarContinuous-v0", inputs=_MOUNTAINCAR_INPUTS, actions=("force",),
    output_kind="continuous", solve_threshold=90.0, max_episode_steps=999,
    action_bounds=((-1.0, 1.0),), enforced=_MOUNTAINCAR_ENFORCED,
)
_LANDER_INPUTS = _inputs([
    ("p_x", "horizontal position p_x", "m", -2.5, 2.5),
    ("p_y", "vertical position p_y", "m", -2.5, 2.5),
    ("v_x", "horizontal velocity v_x", "m/s", -10.0, 10.0),
    ("v_y", "vertical velocity v_y", "m/s", -10.0, 10.0),
    ("theta", "angle from vertical θ", "rad", -2 * math.pi, 2 * math.pi),
    ("omega", "angular velocity ω", "rad/s", -10.0, 10.0),
    ("left_leg", "left leg contact c_l", "", 0.0, 1.0),
    ("right_leg", "right leg contact c_r", "", 0.0, 1.0),
])
# Chapter 3.2 (LunarLander-v2): p ±1.5 m, v ±5 m/s, θ ±π rad, ω ±5 rad/s, legs {0, 1}.
_LANDER_SCALES = ((-1.5, 1.5), (-1.5, 1.5), (-5.0, 5.0), (-5.0, 5.0), (-math.pi, math.pi),
                  (-5.0, 5.0), (0.0, 1.0), (0.0, 1.0))
_LANDER = TaskSpec(
    id="LunarLander-v3", inputs=_LANDER_INPUTS, actions=("nop", "left", "main", "right"),
    solve_threshold=200.0, max_episode_steps=1000, scales=_LANDER_SCALES,
    enforced=_LANDER_ENFORCED,
)
_LANDER_CONT = TaskSpec(
    id="LunarLander-v3", inputs=_LANDER_INPUTS, actions=("main", "lateral"),
    output_kind="continuous", solve_threshold=200.0, max_episode_steps=1000,
    scales=_LANDER_SCALES, env_kwargs=(("continuous", True),),
    action_bounds=((-1.0, 1.0), (-1.0, 1.0)), enforced=_LANDER_ENFORCED,
)
# The same task under gymnasium's own id for it, so a config (and a policy file's task id)
# can name it with one string: ``dtcc test`` finds the task again from the id alone.
_LANDER_CONT_ID = TaskSpec(
    id="LunarLanderContinuous-v3", inputs=_LANDER_INPUTS, actions=("main", "lateral"),
    output_kind="continuous", solve_threshold=200.0, max_episode_steps=1000,
    scales=_LANDER_SCALES, action_bounds=((-1.0, 1.0), (-1.0, 1.0)), enforced=_LANDER_ENFORCED,
)

BUILTIN_TASKS: dict[str, TaskSpec] = {
    "CartPole-v1": _CARTPOLE,
    "MountainCar-v0": _MOUNTAINCAR,
    "MountainCarContinuous-v0": _MOUNTAINCAR_CONT,
    "LunarLander-v3": _LANDER,
    "LunarLanderContinuous-v3": _LANDER_CONT_ID,
}
"""The thesis' environments with reviewer-facing names (LunarLander-v3 replaces v2)."""


def get_task(task_id: str, **kwargs: Any) -> TaskSpec:
    """The spec of a gymnasium task, built in or read from the environment's spaces.

    Args:
        task_id: A registered id (``CartPole-v1``) or ``module:Env-vN``, which imports
            ``module`` first so it can register the environment (gymnasium's own syntax);
            only a module the user allowed (``dtcc.tasks.imports``, ``--allow-import``).
        **kwargs: Keyword arguments for ``gymnasium.make``; ``LunarLander-v3`` with
            ``continuous=True`` gives the continuous built-in spec.

    Raises:
        DtccError: Unknown id (with close matches), or a space dtcc cannot drive.
    """
    if task_id == "LunarLander-v3" and kwargs == {"continuous": True}:
        return _LANDER_CONT
    if task_id in BUILTIN_TASKS and not kwargs:
        return BUILTIN_TASKS[task_id]
    return _generic(task_id, kwargs)


def _unknown(task_id: str, error: Exception) -> DtccError:
    name = task_id.split(":")[-1]
    close = difflib.get_close_matches(name, list(gymnasium.registry), n=3, cutoff=0.6)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    return DtccError(f"task {task_id}", f"unknown gymnasium environment ({error}){hint}")


def _generic(task_id: str, kwargs: Mapping[str, Any]) -> TaskSpec:
    """Read names and bounds from the spaces: inputs ``x0, x1, …``, actions ``a0, a1, …``."""
    if ":" in task_id:  # gymnasium would import the module: only if the user allowed it
        check_import(task_id)
    try:
        env = gymnasium.make(task_id, disable_env_checker=True, **kwargs)
    except (gymnasium.error.Error, ModuleNotFoundError) as error:
        raise _unknown(task_id, error) from None
    try:
        obs_space, act_space = env.observation_space, env.action_space
        limit = env.spec.max_episode_steps if env.spec is not None else None
        threshold = env.spec.reward_threshold if env.spec is not None else None
    finally:
        env.close()
    box = gymnasium.spaces.Box
    if not isinstance(obs_space, box) or len(obs_space.shape) != 1:
        raise DtccError(f"task {task_id}",
                        f"observation space {obs_space} is not a flat Box; dtcc needs a vector")
    lows, highs = obs_space.low.tolist(), obs_space.high.tolist()
    inputs = tuple(
        InputSpec(f"x{i}", f"observation {i}", "", _bound(lo), _bound(hi))
        for i, (lo, hi) in enumerate(zip(lows, highs, strict=True))
    )
    bounds: tuple[tuple[float, float], ...] = ()
    if isinstance(act_space, gymnasium.spaces.Discrete):
        actions, kind = tuple(f"a{i}" for i in range(int(act_space.n))), "discrete"
    elif isinstance(act_space, box) and len(act_space.shape) == 1:
        actions, kind = tuple(f"u{i}" for i in range(act_space.shape[0])), "continuous"
        bounds = tuple((float(lo), float(hi)) for lo, hi in
                       zip(act_space.low.tolist(), act_space.high.tolist(), strict=True))
    else:
        raise DtccError(f"task {task_id}",
                        f"action space {act_space} is neither Discrete nor a flat Box")
    free = _FREE32 if obs_space.dtype == np.float32 else (-_INF, _INF)
    return TaskSpec(
        id=task_id, inputs=inputs, actions=actions, output_kind=kind,  # type: ignore[arg-type]
        enforced=(free,) * len(inputs),
        solve_threshold=math.inf if threshold is None else float(threshold),
        max_episode_steps=limit, env_kwargs=tuple(sorted(kwargs.items())),
        action_bounds=bounds,
    )


def _bound(value: float) -> float:
    """Box bounds at float32's extremes mean "unbounded"; keep them infinite, not 3.4e38."""
    return value if abs(value) < float(np.finfo(np.float32).max) else math.copysign(_INF, value)
