"""Behaviour clustering that skips evaluations (thesis section 5.2.3, Figure 5.5).

Each generation, separately per population, DBSCAN groups individuals whose behaviours are
within ``eps_g = eps_0 * gamma**g``; only one representative per cluster (the member with
the least mean distance to the other members, the first on ties) and every noise point are
evaluated, and the other members copy their representative's fitness. Behaviours:

- a kernel set: its coordinates on ``vision_samples`` frames drawn from one random-action
  episode recorded at the start of the run (a vector of 2k x samples integers);
- a tree: the one-hot of its action on ``tree_samples`` coordinate vectors drawn uniformly
  from the vision module's output space (two differing actions are sqrt(2) apart).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from dtcc.ir.nodes import Action, Tree
from dtcc.ir.walk import leaves
from dtcc.kinds.vision.stage import VisionStage
from dtcc.rl.closure import compile_tree
from dtcc.tasks.atari import Frame

__all__ = ["representatives", "tree_behaviour", "tree_actions", "vision_behaviour"]


def representatives(behaviours: NDArray[np.float64], eps: float,
                    min_samples: int) -> list[int]:
    """For each individual, the index whose evaluation stands for it (itself if noise)."""
    from sklearn.cluster import DBSCAN

    n = len(behaviours)
    found = list(range(n))
    if n < 2:
        return found
    labels = DBSCAN(eps=eps, min_samples=min_samples).fit(behaviours).labels_
    for label in sorted(set(labels.tolist()) - {-1}):
        members = np.flatnonzero(labels == label)
        points = behaviours[members]
        distances = np.sqrt(((points[:, None, :] - points[None, :, :]) ** 2).sum(axis=2))
        centre = int(members[int(np.argmin(distances.mean(axis=1)))])
        for m in members.tolist():
            found[m] = centre
    return found


def tree_actions(tree: Tree) -> dict[int, int]:
    """Leaf id -> fixed action."""
    found: dict[int, int] = {}
    for leaf in leaves(tree):
        assert isinstance(leaf.output, Action)
        found[leaf.id] = leaf.output.k
    return found


def tree_behaviour(tree: Tree, samples: NDArray[np.int64], n_actions: int) -> NDArray[np.float64]:
    """One-hot actions of ``tree`` on each row of ``samples``, concatenated."""
    fn, actions = compile_tree(tree), tree_actions(tree)
    out = np.zeros((len(samples), n_actions))
    for i, row in enumerate(samples.tolist()):
        out[i, actions[fn(tuple(row))]] = 1.0
    return out.reshape(-1)


def vision_behaviour(stage: VisionStage, frames: Sequence[Frame]) -> NDArray[np.float64]:
    """The stage's coordinates on each frame, concatenated."""
    scanner = stage.scanner(frames[0])
    return np.asarray([c for f in frames for c in scanner.coordinates(f)], dtype=np.float64)
