"""A task's feature stage as the episode loop uses it: one fast function per run.

The stage itself is the registered object of ``dtcc.ir.features`` (the same one the
reference and the emitters consult); this module only supplies what a gymnasium task adds:
which bounds a stage reads. A stage that ``uses_scales`` (``minmax``) reads the task's
``scales`` — the thesis' working ranges where the observation space is unbounded — so the
``InputSpec``s a program carries hold those, and the emitted code scales by the same range.
Stages return a function over tuples of floats so the loop never touches numpy per step.
"""

from __future__ import annotations

from dtcc.errors import ConfigError, DtccError
from dtcc.ir.features import FeatureStage, ObservationMap, minmax_range_ok, stage_for
from dtcc.ir.program import Features, InputSpec
from dtcc.tasks.spec import TaskSpec

__all__ = ["ObservationMap", "feature_stage", "minmax_bounds", "program_inputs"]


def minmax_bounds(task: TaskSpec) -> tuple[tuple[float, float], ...]:
    """The ``(low, high)`` each input is normalised by.

    Raises:
        ConfigError: An input has no finite range (neither bounds nor a thesis range), so
            min-max normalisation would divide by infinity.
    """
    for spec, (low, high) in zip(task.inputs, task.scales, strict=True):
        if not minmax_range_ok(low, high):
            raise ConfigError(
                "features", f"minmax: input {spec.name!r} of {task.id} has no finite range "
                f"[{low}, {high}]; use features = 'identity' or give the task finite scales")
    return task.scales


def _stage(task: TaskSpec, features: Features | None) -> FeatureStage:
    try:
        return stage_for("identity" if features is None else features.kind)
    except DtccError as exc:
        raise ConfigError("features", f"{exc.what} for task {task.id}") from None


def feature_stage(task: TaskSpec, features: Features | None = None) -> ObservationMap:
    """A fast function ``raw observation tuple -> tree input tuple``.

    Raises:
        ConfigError: Unknown feature stage, or ``minmax`` on an input without a finite range.
    """
    inputs = program_inputs(task, features)
    return _stage(task, features).scalar(inputs)


def program_inputs(task: TaskSpec, features: Features | None = None) -> tuple[InputSpec, ...]:
    """The ``InputSpec`` tuple a ``Program`` with this feature stage should carry.

    Emitters read the bounds of a scaling stage's inputs as its range, so for such a stage
    the bounds are replaced by the scales actually used; otherwise the task's sound
    observation bounds are kept.

    Raises:
        ConfigError: Unknown feature stage, or a scaling stage on an input without a range.
    """
    if not _stage(task, features).uses_scales:
        return task.inputs
    return tuple(InputSpec(s.name, s.label, s.unit, low, high)
                 for s, (low, high) in zip(task.inputs, minmax_bounds(task), strict=True))
