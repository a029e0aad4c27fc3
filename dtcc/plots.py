"""PNG figures of a run, drawn with matplotlib's non-interactive backend."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

__all__ = ["fitness_plot"]


def fitness_plot(
    path: str | os.PathLike[str],
    generations: Sequence[int],
    best: Sequence[float],
    mean: Sequence[float],
    title: str,
    threshold: float | None = None,
) -> Path:
    """Best and mean fitness per generation (the thesis' Figures 3.2–3.7), written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    ax.plot(generations, best, label="best", color="tab:blue", linewidth=2)
    ax.plot(generations, mean, label="mean (valid)", color="tab:orange", linewidth=1)
    if threshold is not None:
        ax.axhline(threshold, color="tab:green", linestyle="--", linewidth=1, label="solved")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness (mean training return)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".png", dir=target.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, format="png")
        os.replace(tmp, target)
    finally:
        plt.close(fig)
        Path(tmp).unlink(missing_ok=True)
    return target
