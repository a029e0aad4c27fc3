"""PNG figures drawn with matplotlib's Agg canvas (a run's fitness curve: ``dtcc.curves``).

Figures are ``matplotlib.figure.Figure`` objects made by ``new_figure``, never pyplot's:
pyplot's import (a tenth of a second here) and its global registry of open figures buy
nothing for a file written once.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from dtcc.artifacts import write_bytes
from dtcc.curves import BLUE, GREEN, ORANGE, Curve, curves_png

__all__ = ["actions_plot", "colour_map", "fitness_plot", "new_figure", "png_bytes",
           "save_figure"]


def fitness_plot(
    path: str | os.PathLike[str],
    generations: Sequence[int],
    best: Sequence[float],
    mean: Sequence[float],
    title: str,
    threshold: float | None = None,
) -> Path:
    """Best and mean fitness per generation (the thesis' Figures 3.2–3.7), written atomically."""
    solved = None if threshold is None else Curve("solved", [threshold], GREEN, 1.0, True)
    return curves_png(path, generations, [Curve("best", best, BLUE, 2.0),
                                          Curve("mean (valid)", mean, ORANGE, 1.0)],
                      title=title, ylabel="fitness (mean training return)", threshold=solved)


def new_figure(size: tuple[float, float], dpi: int, *grid: int, **layout: Any
               ) -> tuple[Any, Any]:
    """A figure of ``size`` inches and its axes: ``Figure.subplots(*grid, **layout)``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=dpi)
    return fig, fig.subplots(*grid, **layout)


def colour_map(name: str, n: int | None = None) -> Any:
    """Matplotlib's registered colour map ``name``, resampled to ``n`` colours if given."""
    from matplotlib import colormaps

    found = colormaps[name]
    return found if n is None else found.resampled(n)


def save_figure(fig: Any, path: str | os.PathLike[str]) -> Path:
    """Write the figure as PNG by the rules of every artefact (``write_bytes``)."""
    return write_bytes(path, png_bytes(fig))


def png_bytes(fig: Any) -> bytes:
    """The figure rendered as PNG by the Agg canvas."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()


def actions_plot(
    path: str | os.PathLike[str],
    means: Sequence[Sequence[Sequence[float]]],
    stds: Sequence[Sequence[Sequence[float]]],
    components: Sequence[str],
    title: str,
    bounds: Sequence[tuple[float, float]] = (),
    units: Sequence[str] = (),
) -> Path:
    """The co-evolved action values per generation (the thesis' Figures 4.5–4.6).

    Args:
        path: Where to write the PNG.
        means: Per generation, the population mean of every (slot, component).
        stds: Per generation, the population standard deviation, same shape.
        components: Names of the action components: one panel each.
        title: Figure title.
        bounds: ``(low, high)`` per component, drawn as the panel's limits.
        units: Unit per component for the axis labels ("" for none).
    """
    n_slots = len(means[0]) if means else 0
    fig, axes = new_figure((7, 3 * len(components)), 110, len(components), 1, squeeze=False,
                           sharex=True)
    generations = list(range(len(means)))
    colours = colour_map("tab10")
    for j, (ax, name) in enumerate(zip(axes[:, 0], components, strict=True)):
        for k in range(n_slots):
            mean = [g[k][j] for g in means]
            std = [g[k][j] for g in stds]
            colour = colours(k % 10)
            ax.plot(generations, mean, color=colour, linewidth=1.5, label=f"slot {k}")
            ax.fill_between(generations, [m - s for m, s in zip(mean, std, strict=True)],
                            [m + s for m, s in zip(mean, std, strict=True)], color=colour,
                            alpha=0.15, linewidth=0)
        if j < len(bounds):
            ax.set_ylim(bounds[j][0] - 0.05, bounds[j][1] + 0.05)
        unit = units[j] if j < len(units) and units[j] else ""
        ax.set_ylabel(f"{name} [{unit}]" if unit else name)
        ax.grid(alpha=0.3)
    axes[0, 0].set_title(title, fontsize="medium")
    axes[-1, 0].set_xlabel("generation")
    axes[0, 0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    fig.tight_layout()
    return save_figure(fig, path)
