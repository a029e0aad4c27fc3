"""Decision-region plots: the input plane coloured by the answer, with visited states on top.

For a tree over one or two inputs the plot is the whole policy; for a larger tree the
reviewer names a pair and every other input is held at the median of the visited states,
which the plot's title says. Colours come from running the reference semantics on a grid,
so the picture is the deployed decision, not a reading of the rules.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from dtcc.emit import resolve
from dtcc.errors import DtccError
from dtcc.ir.execute import act
from dtcc.ir.walk import expr_vars, splits
from dtcc.plots import colour_map, new_figure, save_figure
from dtcc.policy import Policy
from dtcc.review.subject import subject

__all__ = ["chosen_inputs", "regions_plot", "used_inputs"]

_GRID = 220


def chosen_inputs(policy: Policy, names: Sequence[str] | None) -> list[int]:
    """The inputs to plot: those named, or the tree's own when it reads one or two.

    Raises:
        DtccError: unknown names, not one or two of them, or a tree over more inputs and no
            choice made.
    """
    inputs = [spec.name for spec in policy.program.inputs]
    if names:
        unknown = [n for n in names if n not in inputs]
        if unknown or not 1 <= len(names) <= 2:
            raise DtccError("--inputs", f"name one or two of {', '.join(inputs)}")
        return [inputs.index(n) for n in names]
    used = used_inputs(policy)
    if not used:
        return [0]
    if len(used) > 2:
        raise DtccError("--regions", f"the tree reads {len(used)} inputs; choose a pair with "
                                     "--inputs a,b")
    return used


def used_inputs(policy: Policy) -> list[int]:
    """The raw inputs the deployed tree reads (after the feature stage is substituted)."""
    raw = subject(policy).raw_tree
    return sorted({i for s in splits(raw) for side in (s.test.left, s.test.right)
                   for i in expr_vars(side)})


def regions_plot(path: str | os.PathLike[str], policy: Policy, chosen: Sequence[int],
                 states: Sequence[Sequence[float]], title: str) -> Path:
    """Write the decision-region PNG of ``policy`` over the ``chosen`` raw inputs."""
    from matplotlib.patches import Rectangle

    program = resolve(policy)
    data = np.asarray(states, dtype=np.float64)
    base = np.median(data, axis=0)
    axes = [_span(data[:, i]) for i in chosen]
    xs = np.linspace(*axes[0], _GRID)
    ys = np.linspace(*axes[1], _GRID) if len(chosen) == 2 else np.array([0.0])
    codes, labels = _answers(program, base, chosen, xs, ys)
    fig, ax = new_figure((6.4, 4.6 if len(chosen) == 2 else 2.4), 110)
    cmap = colour_map("tab10", max(len(labels), 1))
    extent = (xs[0], xs[-1], ys[0], ys[-1]) if len(chosen) == 2 else (xs[0], xs[-1], 0, 1)
    ax.imshow(codes, origin="lower", aspect="auto", extent=extent, cmap=cmap,
              vmin=-0.5, vmax=len(labels) - 0.5, alpha=0.55, interpolation="nearest")
    shown = data[:: max(1, len(data) // 3000)]
    ax.scatter(shown[:, chosen[0]], shown[:, chosen[1]] if len(chosen) == 2 else
               np.full(len(shown), 0.5), s=2, color="black", alpha=0.4, label="visited states")
    handles = [Rectangle((0, 0), 1, 1, color=cmap(k), alpha=0.55) for k in range(len(labels))]
    ax.legend(handles + [ax.collections[0]], [*labels, "visited states"], loc="upper left",
              bbox_to_anchor=(1.01, 1.0), fontsize="small")
    specs = program.inputs
    ax.set_xlabel(_axis(specs[chosen[0]].label or specs[chosen[0]].name, specs[chosen[0]].unit))
    if len(chosen) == 2:
        ax.set_ylabel(_axis(specs[chosen[1]].label or specs[chosen[1]].name,
                            specs[chosen[1]].unit))
    else:
        ax.set_yticks([])
    ax.set_title(title, fontsize="small")
    fig.tight_layout()
    return save_figure(fig, path)


def _axis(label: str, unit: str) -> str:
    return f"{label} [{unit}]" if unit else label


def _span(column: np.ndarray) -> tuple[float, float]:
    low, high = float(column.min()), float(column.max())
    pad = 0.1 * (high - low) or 1.0
    return low - pad, high + pad


def _answers(program: object, base: np.ndarray, chosen: Sequence[int], xs: np.ndarray,
             ys: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Per grid cell, the index of the answer among the distinct answers, and their names."""
    from dtcc.ir.program import Program

    assert isinstance(program, Program)
    names: dict[object, int] = {}
    codes = np.zeros((len(ys), len(xs)), dtype=np.int64)
    obs = base.copy()
    for r, y in enumerate(ys):
        if len(chosen) == 2:
            obs[chosen[1]] = y
        for c, x in enumerate(xs):
            obs[chosen[0]] = x
            answer = act(program, obs.tolist())
            codes[r, c] = names.setdefault(answer, len(names))
    outputs = program.outputs
    labels = [outputs.names[a] if isinstance(a, int) and a < len(outputs.names) else str(a)
              for a in names]
    return codes, labels
