"""A whole policy: inputs → feature stage → tree → output decoding.

The tree alone says which leaf fires; the program says what the numbers mean (names, units,
bounds), how raw observations become the tree's inputs, and how a leaf's output becomes an
action. Emitters emit all three stages, so a deployed policy needs nothing else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Final, Literal, TypeAlias

from dtcc.errors import IRError
from dtcc.ir.nodes import Tree

__all__ = [
    "OUTPUT_KINDS",
    "Features",
    "InputSpec",
    "OutputKind",
    "Outputs",
    "Program",
    "Signature",
]

OutputKind: TypeAlias = Literal["discrete", "continuous", "classes", "regression"]
OUTPUT_KINDS: Final = ("discrete", "continuous", "classes", "regression")


@dataclass(frozen=True, slots=True)
class Signature:
    """What the IR layer needs to know of a task: input names and the kind of its outputs.

    ``n_outputs`` is the number of discrete actions, class labels or continuous slots (0 for
    regression). Tasks hand this to ``dtcc.ir.parse``; the IR never imports ``dtcc.tasks``.
    """

    input_names: tuple[str, ...]
    output_kind: OutputKind = "discrete"
    n_outputs: int = 0

    @property
    def n_inputs(self) -> int:
        """Number of inputs the tree may read."""
        return len(self.input_names)


@dataclass(frozen=True, slots=True)
class InputSpec:
    """One observation component: identifier, words for reviewers, unit, and bounds."""

    name: str
    label: str = ""
    unit: str = ""
    low: float = -math.inf
    high: float = math.inf

    def __post_init__(self) -> None:
        if not (self.low <= self.high):
            raise IRError(f"input {self.name!r}: low {self.low} > high {self.high}")


@dataclass(frozen=True, slots=True)
class Features:
    """The stage between raw observations and the tree's inputs.

    ``identity`` passes observations through; ``minmax`` maps each input from its bounds to
    [0, 1] as ``(x - low) / (high - low)`` (the oblique thesis grammars use normalised
    inputs). Other names are registered extractors (vision kernels, battlefield features).
    """

    kind: str = "identity"

    def __post_init__(self) -> None:
        if not self.kind.isidentifier():
            raise IRError(f"feature stage name must be an identifier, got {self.kind!r}")


@dataclass(frozen=True, slots=True)
class Outputs:
    """How a leaf's output becomes what the environment receives.

    ``names`` names the discrete actions or class labels; ``table`` holds the evolved
    continuous actions (one row per slot) for chapter-4 policies.
    """

    kind: OutputKind = "discrete"
    names: tuple[str, ...] = ()
    table: tuple[tuple[float, ...], ...] = field(default=())
    units: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in OUTPUT_KINDS:
            raise IRError(f"unknown output kind {self.kind!r}")
        widths = {len(row) for row in self.table}
        if len(widths) > 1:
            raise IRError("continuous action table rows differ in length")

    @property
    def count(self) -> int:
        """Number of distinct outputs a leaf may select."""
        return len(self.table) if self.kind == "continuous" else len(self.names)


@dataclass(frozen=True, slots=True)
class Program:
    """A complete policy as the emitters see it."""

    inputs: tuple[InputSpec, ...]
    tree: Tree
    outputs: Outputs
    features: Features = Features()
    task_id: str = ""
    task_kind: str = "gymnasium"

    @property
    def signature(self) -> Signature:
        """The view of this program the parser and type checker use."""
        return Signature(tuple(i.name for i in self.inputs), self.outputs.kind, self.outputs.count)
