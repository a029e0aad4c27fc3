"""The rule sheet of a pipeline: the kernels as images, what they find, the tree in words.

One self-contained Markdown file (images are PNG data URIs, so the sheet travels alone):
each kernel's 5 x 5 x 3 weights drawn as colours (min-max per kernel, enlarged); an example
frame with each kernel's detected point marked (the pipeline played from ``reset(seed=0)``
for ``EXAMPLE_STEPS`` steps, so ale-py must be installed to draw it); the decision tree in
words with its complexity M (thesis eq. 3.4). Chapter 5 reports an M' for whole pipelines
without defining it, so the sheet does not invent one: M is the tree's.
"""

from __future__ import annotations

import base64
from typing import Any

import numpy as np

from dtcc.emit.names import one_line
from dtcc.ir.nodes import Action, Leaf, Split, Tree
from dtcc.ir.text import compare_to_text
from dtcc.metrics import complexity
from dtcc.plots import new_figure, png_bytes
from dtcc.policy import Policy
from dtcc.vision.pipeline import pipeline_parts
from dtcc.vision.stage import FRAME_COLS, FRAME_ROWS, KERNEL, SCALE, VisionStage, source_index

__all__ = ["EXAMPLE_STEPS", "emit_sheet", "example_frame"]

EXAMPLE_STEPS = 150
_COLOURS = ("tab:red", "tab:cyan", "yellow", "magenta", "lime", "white", "orange", "blue")


def _png(fig: Any) -> str:
    return "data:image/png;base64," + base64.b64encode(png_bytes(fig)).decode("ascii")


def kernel_image(stage: VisionStage, k: int) -> str:
    """Kernel ``k``'s weights as an RGB image (min-max scaled), a data URI."""
    w = stage.kernels[k].astype(np.float64) / SCALE
    span = float(w.max() - w.min()) or 1.0
    fig, ax = new_figure((1.6, 1.6), 80)
    ax.imshow((w - w.min()) / span, interpolation="nearest")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"kernel {k}", fontsize=8)
    fig.tight_layout()
    return _png(fig)


def example_frame(stage: VisionStage, tree: Tree, env_id: str) -> tuple[Any, tuple[int, ...]]:
    """The frame after ``EXAMPLE_STEPS`` steps of the pipeline from ``reset(seed=0)``."""
    from dtcc.vision.atari import make_env
    from dtcc.vision.evaluate import pipeline_act

    env = make_env(env_id)
    act = pipeline_act(stage, tree)
    frame, _ = env.reset(seed=0)
    for _ in range(EXAMPLE_STEPS):
        frame, _, terminated, truncated, _ = env.step(act(frame))
        if terminated or truncated:
            break
    env.close()
    return frame, stage.coordinates(frame)


def _marked(stage: VisionStage, frame: Any, coords: tuple[int, ...]) -> str:
    """The frame with each kernel's window centre marked, a data URI."""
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


def _words(tree: Tree, names: list[str], actions: tuple[str, ...], level: int = 0) -> list[str]:
    pad = "  " * level
    match tree:
        case Leaf(output=Action(k=k)):
            return [f"{pad}- do **{one_line(actions[k])}** (action {k})"]
        case Split(test=test, then=then, other=other):
            return [f"{pad}- if `{compare_to_text(test, names)}`:",
                    *_words(then, names, actions, level + 1), f"{pad}- otherwise:",
                    *_words(other, names, actions, level + 1)]
        case _:
            raise TypeError(f"not a resolved pipeline tree node: {type(tree).__name__}")


def _metrics(policy: Policy, tree: Tree) -> list[str]:
    m = policy.metrics
    rows = [("training score (best pair)", m.get("train_mean")),
            ("test mean", m.get("test_mean")), ("test std", m.get("test_std")),
            ("test worst / best", None if m.get("test_min") is None
             else f"{m['test_min']:.4g} / {m['test_max']:.4g}"),
            ("test episodes", m.get("test_episodes")),
            ("complexity M of the tree", round(complexity(tree), 2))]
    return ["| figure | value |", "|---|---|",
            *(f"| {k} | {v:.4g} |" if isinstance(v, float) else f"| {k} | {v} |"
              for k, v in rows if v is not None)]


def emit_sheet(policy: Policy, name: str) -> dict[str, str]:
    """``{name}.md``."""
    stage, tree = pipeline_parts(policy)
    program = policy.program
    names = [s.name for s in program.inputs]
    lines = [f"# {one_line(program.task_id)}: vision pipeline", "",
             f"The pipeline reads the raw {FRAME_ROWS} x {FRAME_COLS} x 3 frame, drops the top "
             f"{stage.crop_top} rows (the score), resizes to {stage.size} x {stage.size} "
             "(nearest pixel centre) and correlates each 5 x 5 x 3 kernel with it; the column "
             "and row of each kernel's first best match (0 to "
             f"{stage.out - 1}, top-left origin) are the tree's inputs.", "",
             *_metrics(policy, tree), "", "## Kernels", "",
             " ".join(f"![kernel {k}]({kernel_image(stage, k)})" for k in range(stage.k)), "",
             "Weights drawn as colours: each channel's weight, min-max scaled over the kernel; "
             "bright = strong positive response to that colour.", ""]
    try:
        frame, coords = example_frame(stage, tree, program.task_id)
        where = ", ".join(f"kernel {k} at (x {coords[2 * k]}, y {coords[2 * k + 1]})"
                          for k in range(stage.k))
        image = _marked(stage, frame, coords)
        lines += ["## What the kernels find", "", f"![example frame]({image})", "",
                  f"The frame after {EXAMPLE_STEPS} steps from `reset(seed=0)`: {where}.", ""]
    except ImportError:
        lines += ["(No example frame: ale-py is not installed; `pip install dtcc[atari]`.)", ""]
    lines += ["## The decision tree in words", "",
              *(f"- `{n}`: {s.label}" for n, s in zip(names, program.inputs, strict=True)), "",
              *_words(tree, names, program.outputs.names), ""]
    return {f"{name}.md": "\n".join(lines)}
