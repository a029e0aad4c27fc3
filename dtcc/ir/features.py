"""Feature stages: the registered step from a raw observation to the tree's inputs.

A ``Program`` names its stage (``Features.kind``); the stage itself is an object registered
here with the three faces every part of dtcc needs, so a new stage (battlefield features,
vision kernels) is one new registration, not a new branch in the trainer, the reference or
every emitter:

- ``vector``: numpy over a batch of raw rows (training on tables);
- ``scalar``: the reference semantics for one observation (``dtcc.ir.execute``, and the
  per-step function of the episode loop);
- ``code``: what the emitters print (``StageCode``): each tree input as an IR expression
  over the raw inputs, which every target prints with its own expression printer, plus the
  words that explain the stage in comments and on the rule sheet; or, for a stage that reads
  the whole raw observation at once (``StageBlock``: the battlefield features, the vision
  kernels), the stage's own templates and the plain data they lay out.

A stage may be parameterised: the vision stage's kernels are its parameters, carried by the
artefact (a policy file's ``stage`` object) and handed to every face as ``params`` (JSON
data the stage checks itself; None for the stages without parameters).

Every face checks the inputs first with ``check``, so the reference, the trainer and the
emitters accept and refuse exactly the same programs.

The stages of ``identity`` and ``minmax`` are registered here; the task stages
(``battlefield``, ``vision``) in ``dtcc.tasks.stages``, which every reader of an artefact
imports (policy loading, the emitters).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Final, Protocol

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import DtccError
from dtcc.ir.nodes import BinOp, Const, Expr, Tree, Var

__all__ = ["STAGES", "FeatureStage", "StageBlock", "StageCode", "minmax_range_ok", "register",
           "stage_for"]

Floats = NDArray[np.float64]
Params = Mapping[str, Any] | None
ObservationMap = Callable[[tuple[float, ...]], tuple[float, ...]]


class Bounded(Protocol):
    """What a stage reads of an input spec (``dtcc.ir.program.InputSpec``)."""

    @property
    def name(self) -> str: ...

    @property
    def low(self) -> float: ...

    @property
    def high(self) -> float: ...


@dataclass(frozen=True, slots=True)
class StageBlock:
    """A stage the emitters lay out from its own templates: one function of the raw input.

    The templates are ``{template}.py.j2`` (constants and ``features(...)``),
    ``{template}.h.j2`` (macros and the ``NAME_features`` declaration) and
    ``{template}.c.j2`` (its definition) under ``templates/``; they see ``context`` plus the
    emitter's ``name`` and ``prefix``. The strings below tell the layout how to call the
    stage; ``{prefix}`` in them stands for the C prefix.
    """

    template: str
    """Template stem, e.g. ``stages/vision``."""
    context: Mapping[str, Any]
    """Plain data (strings, numbers, lists of them) the stage templates read."""
    python_params: str
    """Parameters of ``features`` and ``act`` in Python, e.g. ``frame``."""
    c_params: str
    """Parameters of ``NAME_features`` (before its output array) and ``NAME_act`` in C."""
    c_args: str
    """The same parameters as call arguments."""
    c_feature: str
    """Element type of the features array in C (``int``, ``double``)."""
    c_count: str
    """Macro suffix counting the features (``N_INPUTS`` or ``N_FEATURES``)."""
    doc: tuple[str, ...]
    """Lines that explain the stage in a module's docstring or a C comment."""
    sheet_intro: str
    """The rule sheet's paragraph on what the stage reads and what the tree reads."""
    noun: str = "policy"
    """What one tree behind this stage is called (``vision pipeline``)."""
    binary: frozenset[int] = field(default_factory=frozenset)
    """Tree inputs that are 0/1 indicators (a test ``x < c`` with 0 < c <= 1 reads as "no
    <label>" / "<label>" on the rule sheet)."""


@dataclass(frozen=True, slots=True)
class StageCode:
    """What an emitter needs to emit a feature stage; templates see only these strings."""

    derived: tuple[Expr | None, ...]
    """Per tree input: its value as an IR expression over the raw inputs (``Var(j)`` is raw
    input ``j``), or None when the tree reads raw input ``i`` itself. Expressions never
    divide by zero (``check`` guarantees it), so every target prints them as plain code."""
    suffix: str = ""
    """A derived input's local is named ``{input}_{suffix}``."""
    comment: str = ""
    """Comment after a derived input's local (e.g. its range)."""
    rules_heading: str = "Rules (dtcc policy DSL):"
    """The line above the DSL text in code comments: what input names mean in the rules."""
    sheet_note: str = ""
    """The rule sheet's paragraph explaining the stage (empty: none)."""
    symbol: str = "{}"
    """How the rule sheet writes a derived input, ``{}`` standing for the input's symbol."""
    block: StageBlock | None = None
    """Set for a stage laid out by its own templates (then ``derived`` is all None)."""


class FeatureStage(Protocol):
    """A registered feature stage (see the module docstring for its three faces)."""

    @property
    def name(self) -> str:
        """The ``Features.kind`` that selects this stage."""
        ...

    @property
    def uses_scales(self) -> bool:
        """Whether the stage reads each input's bounds as its working range (task scales)."""
        ...

    def check(self, inputs: Sequence[Bounded], params: Params = None) -> None:
        """Raise ``DtccError`` naming the input (or parameter) the stage cannot run on."""
        ...

    def vector(self, inputs: Sequence[Bounded], raw: Floats, params: Params = None) -> Floats:
        """The tree's inputs for a matrix of raw rows (one row per observation)."""
        ...

    def scalar(self, inputs: Sequence[Bounded], params: Params = None) -> ObservationMap:
        """The reference: a function from one raw observation to the tree's inputs."""
        ...

    def code(self, inputs: Sequence[Bounded], params: Params = None) -> StageCode:
        """What the emitters print for this stage."""
        ...

    def sheet(self, tree: Tree, task_id: str, params: Params = None) -> tuple[str, ...]:
        """Rule-sheet lines the stage adds for this tree (images of its parameters, ...)."""
        ...


STAGES: Final[dict[str, FeatureStage]] = {}
"""Every known stage by name; ``register`` adds to it."""


def register(stage: FeatureStage) -> FeatureStage:
    """Make ``stage`` known under its name (refusing a second stage of the same name)."""
    if stage.name in STAGES:
        raise ValueError(f"feature stage {stage.name!r} is registered twice")
    STAGES[stage.name] = stage
    return stage


def stage_for(kind: str, inputs: Sequence[Bounded] | None = None,
              params: Params = None) -> FeatureStage:
    """The stage named ``kind``, checked against ``inputs`` (and ``params``) when given.

    Raises:
        DtccError: No stage has that name, or the stage cannot run on ``inputs``.
    """
    stage = STAGES.get(kind)
    if stage is None:
        raise DtccError("task.features", f"unknown feature stage {kind!r} "
                                         f"(known: {', '.join(sorted(STAGES))})")
    if inputs is not None:
        stage.check(inputs, params)
    return stage


@dataclass(frozen=True, slots=True)
class Identity:
    """The tree reads the raw observation."""

    name: str = "identity"
    uses_scales: bool = False

    def check(self, inputs: Sequence[Bounded], params: Params = None) -> None:
        """Every input is fine as it is."""

    def vector(self, inputs: Sequence[Bounded], raw: Floats, params: Params = None) -> Floats:
        """The rows themselves."""
        return raw

    def scalar(self, inputs: Sequence[Bounded], params: Params = None) -> ObservationMap:
        """The observation itself."""
        return _same

    def code(self, inputs: Sequence[Bounded], params: Params = None) -> StageCode:
        """Nothing to compute: every tree input is its raw input."""
        return StageCode(tuple(None for _ in inputs))

    def sheet(self, tree: Tree, task_id: str, params: Params = None) -> tuple[str, ...]:
        """Nothing to show."""
        return ()


def _same(obs: tuple[float, ...]) -> tuple[float, ...]:
    return obs


def minmax_range_ok(low: float, high: float) -> bool:
    """Whether ``[low, high]`` can scale an input: finite, ``low < high``, finite span."""
    return math.isfinite(low) and math.isfinite(high) and low < high and math.isfinite(
        high - low)


@dataclass(frozen=True, slots=True)
class MinMax:
    """Each input mapped from its bounds to [0, 1] as ``(x - low) / (high - low)``.

    The oblique thesis grammars read normalised inputs. ``high - low`` is one double every
    face computes the same way, and division (not multiplication by a reciprocal) keeps
    every target on the same doubles. Bounds of ±1e308 are refused: their span overflows.
    """

    name: str = "minmax"
    uses_scales: bool = True

    def check(self, inputs: Sequence[Bounded], params: Params = None) -> None:
        """Refuse an input without a usable range (see ``minmax_range_ok``)."""
        for spec in inputs:
            if not minmax_range_ok(spec.low, spec.high):
                raise DtccError(f"task.inputs.{spec.name}",
                                f"min-max scaling needs finite bounds with low < high and a "
                                f"finite span, got [{spec.low!r}, {spec.high!r}]")

    def vector(self, inputs: Sequence[Bounded], raw: Floats, params: Params = None) -> Floats:
        """``(x - low) / span`` column by column (IEEE; numpy never raises here)."""
        self.check(inputs)
        low = np.asarray([s.low for s in inputs], dtype=np.float64)
        span = np.asarray([s.high - s.low for s in inputs], dtype=np.float64)
        with np.errstate(all="ignore"):
            scaled: Floats = (raw - low) / span
        return scaled

    def scalar(self, inputs: Sequence[Bounded], params: Params = None) -> ObservationMap:
        """``(x - low) / span`` per input; ``span`` is finite and positive, so ``/`` is IEEE."""
        self.check(inputs)
        pairs = tuple((s.low, s.high - s.low) for s in inputs)

        def minmax(obs: tuple[float, ...]) -> tuple[float, ...]:
            return tuple([(x - low) / span for x, (low, span) in zip(obs, pairs, strict=True)])

        return minmax

    def code(self, inputs: Sequence[Bounded], params: Params = None) -> StageCode:
        """``(x - low) / span`` per input, the span folded to the double the reference uses."""
        self.check(inputs)
        derived: tuple[Expr | None, ...] = tuple(
            BinOp("/", BinOp("-", Var(i), Const(s.low)), Const(s.high - s.low))
            for i, s in enumerate(inputs))
        return StageCode(
            derived, suffix="scaled", comment="in [0, 1]",
            rules_heading="Rules (dtcc policy DSL; each name is its scaled input "
                          "(x - low) / (high - low)):",
            sheet_note="The tree reads min-max scaled inputs, n(v) = (v − low) / (high − low), "
                       "in [0, 1] within the\nbounds; the rules also give each test in raw "
                       "units.",
            symbol="n({})")

    def sheet(self, tree: Tree, task_id: str, params: Params = None) -> tuple[str, ...]:
        """The sheet note of ``code`` says it all."""
        return ()


IDENTITY: Final = register(Identity())
MINMAX: Final = register(MinMax())

