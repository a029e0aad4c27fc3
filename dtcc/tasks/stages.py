"""The task feature stages, registered: Battlefield's 34 features and the vision kernels.

Both read a whole raw observation, not one input at a time, so their code face is a
``StageBlock``: templates of their own (``templates/stages/``) that the common emitters
include, with the plain data those templates lay out. Their faces:

============  =============================================  ===============================
stage         training (vector)                              reference (scalar)
============  =============================================  ===============================
battlefield   ``battlefield_features`` (numba, else numpy)   ``reference_features``
vision        ``VisionStage.scanner`` (numba, else numpy)    ``VisionStage.coordinates``
============  =============================================  ===============================

A Battlefield raw row is magent2's flat 13 x 13 x 9 view followed by the two game counts one
observation does not hold (live allies, itself included; live enemies). A vision raw row is
the 210 x 160 x 3 frame, flat; the vision stage is parameterised: its kernels (a policy
file's ``stage`` object, checked here: the 5 x 5 x 3 layout is this stage's knowledge).

Importing this module is cheap: numba and the heavy faces load on first use.
"""

from __future__ import annotations

import base64
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Final

import numpy as np

from dtcc.errors import DtccError
from dtcc.ir.features import (
    Bounded,
    Floats,
    ObservationMap,
    Params,
    StageBlock,
    StageCode,
    register,
)
from dtcc.policy_schema import Integer, ListOf, Object, Text
from dtcc.tasks.vision_stage import (
    FRAME_COLS,
    FRAME_ROWS,
    KERNEL,
    Q_LIMIT,
    SCALE,
    TAPS,
    VisionStage,
    source_index,
)

if TYPE_CHECKING:
    from dtcc.ir.nodes import Tree

__all__ = ["BATTLEFIELD", "VISION", "BattlefieldStage", "VisionKernels", "vision_stage"]

_OBS: Final = 13 * 13 * 9
_N_FEATURES: Final = 34
_BINARY: Final = frozenset([*range(12), *range(26, 34)])
"""The 0/1 features: obstacles (0-11) and enemy presence (26-33)."""


def _no_params(name: str, params: Params) -> None:
    if params is not None:
        raise DtccError("stage", f"the {name} feature stage takes no parameters")


@dataclass(frozen=True, slots=True)
class BattlefieldStage:
    """Thesis Table 6.1: 34 features of one agent's raw magent2 view and the game counts."""

    name: str = "battlefield"
    uses_scales: bool = False

    def check(self, inputs: Sequence[Bounded], params: Params = None) -> None:
        """The tree reads the 34 features, no more, no fewer."""
        _no_params(self.name, params)
        if len(inputs) != _N_FEATURES:
            raise DtccError("task.inputs", f"the battlefield stage gives {_N_FEATURES} "
                                           f"features, not {len(inputs)}")

    def vector(self, inputs: Sequence[Bounded], raw: Floats, params: Params = None) -> Floats:
        """Rows of ``1521 + 2`` numbers (view, allies, enemies) -> ``(n, 34)`` features."""
        from dtcc.tasks.battlefield_features import battlefield_features

        self.check(inputs, params)
        rows = np.asarray(raw, dtype=np.float64)
        return battlefield_features(rows[:, :_OBS].reshape(-1, 13, 13, 9),
                                    rows[:, _OBS].astype(np.int64),
                                    rows[:, _OBS + 1].astype(np.int64))

    def scalar(self, inputs: Sequence[Bounded], params: Params = None) -> ObservationMap:
        """``reference_features`` of one row (view, allies, enemies)."""
        from dtcc.tasks.battlefield_features import reference_features

        self.check(inputs, params)

        def features(obs: tuple[float, ...]) -> tuple[float, ...]:
            return tuple(reference_features(list(obs[:_OBS]), int(obs[_OBS]),
                                            int(obs[_OBS + 1])))

        return features

    def code(self, inputs: Sequence[Bounded], params: Params = None) -> StageCode:
        """``templates/stages/battlefield.*``: ``reference_features`` line for line."""
        self.check(inputs, params)
        block = StageBlock(
            template="stages/battlefield",
            context={"n_inputs": _OBS, "n_features": _N_FEATURES, "shape": "13x13x9"},
            python_params="observation, allies, enemies",
            c_params="const double obs[{prefix}_N_INPUTS], int allies, int enemies",
            c_args="obs, allies, enemies", c_feature="double", c_count="N_FEATURES",
            doc=("observation: magent2's raw 13x13x9 minimap-mode view, flat in row, column,",
                 f"channel order ({_OBS} numbers). allies: live agents of the agent's team, "
                 "itself",
                 "included; enemies: live agents of the other team (game-level counts one",
                 f"observation does not hold). The {_N_FEATURES} features are Table 6.1's."),
            sheet_intro="Inputs are Table 6.1's features of each agent's raw observation; "
                        "actions are Table 6.2's.",
            binary=_BINARY)
        return StageCode(tuple(None for _ in inputs), block=block)

    def sheet(self, tree: Tree, task_id: str, params: Params = None) -> tuple[str, ...]:
        """Nothing beyond the words of the features."""
        return ()


_KERNELS: Final = Object({
    "kind": Text(choices=("vision",)), "crop_top": Integer(0, FRAME_ROWS - 1),
    "size": Integer(KERNEL, 512), "scale": Integer(SCALE, SCALE),
    "kernels": ListOf(ListOf(Integer(-Q_LIMIT, Q_LIMIT), nonempty=True), nonempty=True),
}, required=("kind", "kernels"))
"""The parameters: kernel integers q (weight q / 4096), each dy, dx, channel."""


def vision_stage(params: Params) -> VisionStage:
    """The kernels and preprocessing a ``stage`` object describes (checked here).

    Raises:
        DtccError: No parameters, a field of the wrong type or range, or a kernel that does
            not hold 5 x 5 x 3 integers.
    """
    if params is None:
        raise DtccError("stage", "the vision feature stage needs its kernels")
    _KERNELS(dict(params), "stage")
    for i, kernel in enumerate(params["kernels"]):
        if len(kernel) != TAPS:
            raise DtccError(f"stage.kernels[{i}]", f"holds {len(kernel)} integers, not {TAPS} "
                                                   f"({KERNEL} x {KERNEL} x 3)")
    return VisionStage.from_json(dict(params))


def _ints(values: list[int], per_line: int = 16, pad: str = "    ") -> str:
    chunks = [", ".join(str(v) for v in values[i:i + per_line])
              for i in range(0, len(values), per_line)]
    return (",\n" + pad).join(chunks)


def _png(fig: Any) -> str:
    from dtcc.plots import png_bytes

    return "data:image/png;base64," + base64.b64encode(png_bytes(fig)).decode("ascii")


EXAMPLE_STEPS: Final = 150
"""The rule sheet's example frame: the pipeline played this many steps from seed 0."""
_COLOURS: Final = ("tab:red", "tab:cyan", "yellow", "magenta", "lime", "white", "orange",
                   "blue")


@dataclass(frozen=True, slots=True)
class VisionKernels:
    """Thesis Algorithm 5: crop, resize, k integer kernels, each one's first best match."""

    name: str = "vision"
    uses_scales: bool = False

    def check(self, inputs: Sequence[Bounded], params: Params = None) -> None:
        """Valid kernels, and two tree inputs (column, row) per kernel."""
        stage = vision_stage(params)
        if len(inputs) != 2 * stage.k:
            raise DtccError("task.inputs", f"declares {len(inputs)} inputs but {stage.k} "
                                           f"kernels give {2 * stage.k} coordinates")

    def vector(self, inputs: Sequence[Bounded], raw: Floats, params: Params = None) -> Floats:
        """Rows of frames (consecutive frames of one game) -> coordinates, by the scanner."""
        self.check(inputs, params)
        frames = np.asarray(raw).astype(np.uint8).reshape(-1, FRAME_ROWS, FRAME_COLS, 3)
        stage = vision_stage(params)
        if len(frames) == 0:
            return np.empty((0, 2 * stage.k), dtype=np.float64)
        scanner = stage.scanner(frames[0])
        return np.asarray([scanner.coordinates(f) for f in frames], dtype=np.float64)

    def scalar(self, inputs: Sequence[Bounded], params: Params = None) -> ObservationMap:
        """The definition (all 75 taps, integer sums) on one flat frame."""
        self.check(inputs, params)
        stage = vision_stage(params)

        def coordinates(obs: tuple[float, ...]) -> tuple[float, ...]:
            frame = np.asarray(obs).astype(np.uint8).reshape(FRAME_ROWS, FRAME_COLS, 3)
            return tuple(float(c) for c in stage.coordinates(frame))

        return coordinates

    def code(self, inputs: Sequence[Bounded], params: Params = None) -> StageCode:
        """``templates/stages/vision.*``: the same integers, the same first maximum."""
        self.check(inputs, params)
        stage = vision_stage(params)
        rows = [r + stage.crop_top for r in source_index(stage.size, FRAME_ROWS - stage.crop_top)]
        cols = source_index(stage.size, FRAME_COLS)
        flat = [[int(v) for v in k.reshape(-1)] for k in stage.kernels]
        context = {
            "size": stage.size, "out": stage.out, "k": stage.k, "kernel": KERNEL,
            "n_bytes": FRAME_ROWS * FRAME_COLS * 3, "row_bytes": FRAME_COLS * 3,
            "rows": _ints(rows), "cols": _ints(cols), "col_bytes": _ints([3 * c for c in cols]),
            "py_kernels": [_ints(q, 15, "     ") for q in flat],
            "c_kernels": [_ints(q, 12, "     ") for q in flat], "scale": SCALE,
        }
        block = StageBlock(
            template="stages/vision", context=context, python_params="frame",
            c_params="const unsigned char frame[210 * 160 * 3]", c_args="frame",
            c_feature="int", c_count="N_INPUTS",
            doc=(f"Crop the top {stage.crop_top} rows, resize to {stage.size} x {stage.size} "
                 "(nearest pixel centre), correlate each 5 x 5 x 3",
                 f"kernel (integer weights q, weight q / {SCALE}), take the first maximum's "
                 "column and row,", "then decide with the tree."),
            sheet_intro=f"The pipeline reads the raw {FRAME_ROWS} x {FRAME_COLS} x 3 frame, "
                        f"drops the top {stage.crop_top} rows (the score), resizes to "
                        f"{stage.size} x {stage.size} (nearest pixel centre) and correlates "
                        "each 5 x 5 x 3 kernel with it; the column and row of each kernel's "
                        f"first best match (0 to {stage.out - 1}, top-left origin) are the "
                        "tree's inputs.", noun="vision pipeline")
        return StageCode(tuple(None for _ in inputs), block=block)

    def sheet(self, tree: Tree, task_id: str, params: Params = None) -> tuple[str, ...]:
        """The kernels as images and an example frame with what each kernel found."""
        stage = vision_stage(params)
        lines = ["## Kernels", "",
                 " ".join(f"![kernel {k}]({_kernel_image(stage, k)})" for k in range(stage.k)),
                 "", "Weights drawn as colours: each channel's weight, min-max scaled over the "
                 "kernel; bright = strong positive response to that colour.", ""]
        try:
            frame, coords = _example_frame(stage, tree, task_id)
        except ImportError:
            return (*lines, "(No example frame: ale-py is not installed; "
                            "`pip install dtcc[atari]`.)", "")
        where = ", ".join(f"kernel {k} at (x {coords[2 * k]}, y {coords[2 * k + 1]})"
                          for k in range(stage.k))
        return (*lines, "## What the kernels find", "",
                f"![example frame]({_marked(stage, frame, coords)})", "",
                f"The frame after {EXAMPLE_STEPS} steps from `reset(seed=0)`: {where}.", "")


def _kernel_image(stage: VisionStage, k: int) -> str:
    """Kernel ``k``'s weights as an RGB image (min-max scaled), a data URI."""
    from dtcc.plots import new_figure

    w = stage.kernels[k].astype(np.float64) / SCALE
    span = float(w.max() - w.min()) or 1.0
    fig, ax = new_figure((1.6, 1.6), 80)
    ax.imshow((w - w.min()) / span, interpolation="nearest")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"kernel {k}", fontsize=8)
    fig.tight_layout()
    return _png(fig)


def _example_frame(stage: VisionStage, tree: Tree, env_id: str) -> tuple[Any, tuple[int, ...]]:
    """The frame after ``EXAMPLE_STEPS`` steps of the pipeline from ``reset(seed=0)``."""
    from dtcc.ir.interpret import interpret
    from dtcc.ir.nodes import Action
    from dtcc.tasks.atari import make_env

    env = make_env(env_id)
    frame, _ = env.reset(seed=0)
    scanner = stage.scanner(frame)
    for _ in range(EXAMPLE_STEPS):
        leaf = interpret(tree, [float(c) for c in scanner.coordinates(frame)])
        if not isinstance(leaf.output, Action):
            raise DtccError("tree", f"leaf {leaf.id} has no fixed action")
        frame, _, terminated, truncated, _ = env.step(leaf.output.k)
        if terminated or truncated:
            break
    env.close()
    return frame, stage.coordinates(frame)


def _marked(stage: VisionStage, frame: Any, coords: tuple[int, ...]) -> str:
    """The frame with each kernel's window centre marked, a data URI."""
    from dtcc.plots import new_figure

    rows = [r + stage.crop_top for r in source_index(stage.size, FRAME_ROWS - stage.crop_top)]
    cols = source_index(stage.size, FRAME_COLS)
    fig, ax = new_figure((3.2, 4.2), 90)
    ax.imshow(frame)
    half = KERNEL // 2
    for k in range(stage.k):
        x, y = cols[coords[2 * k] + half], rows[coords[2 * k + 1] + half]
        ax.plot([x], [y], marker="o", markersize=12, markerfacecolor="none",
                markeredgewidth=2, color=_COLOURS[k % len(_COLOURS)], label=f"kernel {k}")
    ax.axhline(stage.crop_top - 0.5, color="white", linewidth=0.5, linestyle=":")
    ax.legend(loc="lower left", fontsize=7)
    ax.set_xticks([])
    ax.set_yticks([])
    fig.tight_layout()
    return _png(fig)


BATTLEFIELD: Final = register(BattlefieldStage())
VISION: Final = register(VisionKernels())
