"""The feature stage between raw observations and the tree's inputs, as plain Python.

Stages return a function over tuples of floats so the episode loop never touches numpy per
step. ``minmax`` maps each input to [0, 1] as ``(x - low) / (high - low)`` (the oblique
thesis grammars read normalised inputs); the ``(low, high)`` pairs are the task's
``scales`` — the thesis' working ranges where the observation space is unbounded.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from dtcc.errors import ConfigError
from dtcc.ir.program import Features, InputSpec
from dtcc.tasks.spec import TaskSpec

__all__ = ["FeatureStage", "feature_stage", "minmax_bounds", "program_inputs"]

FeatureStage = Callable[[tuple[float, ...]], tuple[float, ...]]


def _identity(obs: tuple[float, ...]) -> tuple[float, ...]:
    return obs


def minmax_bounds(task: TaskSpec) -> tuple[tuple[float, float], ...]:
    """The ``(low, high)`` each input is normalised by.

    Raises:
        ConfigError: An input has no finite range (neither bounds nor a thesis range), so
            min-max normalisation would divide by infinity.
    """
    for spec, (low, high) in zip(task.inputs, task.scales, strict=True):
        if not (math.isfinite(low) and math.isfinite(high)) or high <= low:
            raise ConfigError(
                "features", f"minmax: input {spec.name!r} of {task.id} has no finite range "
                f"[{low}, {high}]; use features = 'identity' or give the task finite scales")
    return task.scales


def feature_stage(task: TaskSpec, features: Features | None = None) -> FeatureStage:
    """A fast function ``raw observation tuple -> tree input tuple``.

    Raises:
        ConfigError: Unknown feature stage, or ``minmax`` on an input without a finite range.
    """
    kind = "identity" if features is None else features.kind
    if kind == "identity":
        return _identity
    if kind != "minmax":
        raise ConfigError("features", f"unknown feature stage {kind!r} for task {task.id}")
    # Division, not multiplication by a reciprocal: the emitted policies and the reference
    # (dtcc.ir.execute) compute (x - low) / (high - low), and the doubles must agree.
    pairs = tuple((low, high - low) for low, high in minmax_bounds(task))

    def minmax(obs: tuple[float, ...]) -> tuple[float, ...]:
        return tuple([(x - low) / span for x, (low, span) in zip(obs, pairs, strict=True)])

    return minmax


def program_inputs(task: TaskSpec, features: Features | None = None) -> tuple[InputSpec, ...]:
    """The ``InputSpec`` tuple a ``Program`` with this feature stage should carry.

    Emitters read the bounds of a ``minmax`` program's inputs as the normalisation range, so
    for ``minmax`` the bounds are replaced by the scales actually used; otherwise the task's
    sound observation bounds are kept.
    """
    if features is None or features.kind != "minmax":
        return task.inputs
    return tuple(InputSpec(s.name, s.label, s.unit, low, high)
                 for s, (low, high) in zip(task.inputs, minmax_bounds(task), strict=True))
