"""PNG figures of a tabular run: the Pareto scatter and per-leaf class-count histograms."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from dtcc.plots import new_figure, save_figure

__all__ = ["leaf_histograms", "pareto_plot"]


def pareto_plot(path: str | os.PathLike[str], axes: tuple[str, str],
                population: Sequence[tuple[float, float]],
                front: Sequence[tuple[float, float]], chosen: tuple[float, float],
                title: str) -> Path:
    """Final population (grey), its first front (blue) and the chosen tree (red star)."""
    fig, ax = new_figure((6, 4.5), 110)
    if population:
        ax.scatter(*zip(*population, strict=True), s=10, color="0.7", label="population")
    if front:
        ordered = sorted(front)
        ax.plot(*zip(*ordered, strict=True), "o-", color="tab:blue", markersize=5,
                label="Pareto front")
    ax.scatter([chosen[0]], [chosen[1]], marker="*", s=180, color="tab:red", zorder=3,
               label="best.policy.json")
    ax.set_xlabel(axes[0])
    ax.set_ylabel(axes[1])
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path)


def leaf_histograms(path: str | os.PathLike[str], classes: Sequence[str],
                    counts: Sequence[tuple[str, Sequence[int]]], title: str) -> Path:
    """One bar chart of training class counts per leaf (thesis Figures 7.9–7.15)."""
    n = max(len(counts), 1)
    cols = min(n, 4)
    rows = (n + cols - 1) // cols
    fig, axes = new_figure((3 * cols, 2.4 * rows), 100, rows, cols, squeeze=False)
    for i, ax in enumerate(axes.flat):
        if i >= len(counts):
            ax.axis("off")
            continue
        label, values = counts[i]
        ax.bar(range(len(values)), values, color="tab:blue")
        ax.set_xticks(range(len(values)))
        ax.set_xticklabels([c[:10] for c in classes], fontsize=7, rotation=30)
        ax.set_title(label, fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
