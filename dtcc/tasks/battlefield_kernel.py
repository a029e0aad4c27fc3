"""The 34 battlefield features as one numba loop over agents (needs numba).

The numpy face in ``dtcc.tasks.battlefield_features`` makes about twenty array operations
per step, each a few microseconds on 12 small observations, and so cost as much as
magent2's own step. This loop reads each agent's observation once, cell by cell, in the
order of
``reference_features``; its doubles are the reference's: the same widening of float32
cells, the same division for the bins, and sums that are exact in any order (see
``dtcc.tasks.battlefield_features._densities``). ``tests/kinds/team/test_features.py``
checks it bit for bit against both other faces on recorded observations.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dtcc.jit import njit

__all__ = ["features_into"]

_ROWS = np.array([4, 6, 6, 8, 5, 5, 5, 6, 6, 7, 7, 7], dtype=np.int64)
_COLS = np.array([6, 4, 8, 6, 5, 6, 7, 5, 7, 5, 6, 7], dtype=np.int64)
"""Cells of features 0–11: two squares above, left, right, below; then the 8 neighbours."""


@njit(cache=True)
def _bin(value: Any, width: float) -> int:
    """``min(max(int(value / width + 1e-4), 0), 12)``, the reference's own-bin rule."""
    return min(max(int(np.float64(value) / width + 1e-4), 0), 12)


@njit(cache=True)
def _density(obs: Any, a: int, channel: int, own: float, bx: int, by: int, out: Any,
             at: int) -> None:
    """Above, left, same (cleaned own bin), right, below of one minimap channel."""
    above = left = right = below = 0.0
    for r in range(13):
        for c in range(13):
            v = np.float64(obs[a, r, c, channel])
            if r < by:
                above += v
            elif r > by:
                below += v
            if c < bx:
                left += v
            elif c > bx:
                right += v
    out[a, at] = above
    out[a, at + 1] = left
    out[a, at + 2] = max(np.float64(obs[a, by, bx, channel]) - own, 0.0)
    out[a, at + 3] = right
    out[a, at + 4] = below


@njit(cache=True)
def features_into(obs: Any, allies: Any, enemies: Any, width: float, out: Any) -> None:
    """Write the ``(n, 34)`` features of ``(n, 13, 13, 9)`` observations into ``out``.

    ``allies`` and ``enemies`` are per agent, as ``battlefield_features`` takes them;
    ``width`` is one minimap bin (``dtcc.tasks.battlefield_features.BIN``).
    """
    for a in range(obs.shape[0]):
        for k in range(12):
            r, c = _ROWS[k], _COLS[k]
            wall = obs[a, r, c, 0] > 0 or (obs[a, r, c, 1] > 0 and obs[a, r, c, 2] > 0)
            out[a, k] = 1.0 if wall else 0.0
        bx, by = _bin(obs[a, 0, 0, 7], width), _bin(obs[a, 0, 0, 8], width)
        mates = max(np.float64(allies[a]), 1.0)
        _density(obs, a, 3, 1.0 + 1.0 / mates, bx, by, out, 12)
        _density(obs, a, 6, 1.0, bx, by, out, 17)
        up = lt = rt = dn = 0
        for r in range(13):
            for c in range(13):
                if obs[a, r, c, 4] > 0 and obs[a, r, c, 5] > 0:
                    up += r < 6
                    dn += r > 6
                    lt += c < 6
                    rt += c > 6
        divisor = max(np.float64(enemies[a]), 1.0)
        out[a, 22], out[a, 23] = up / divisor, lt / divisor
        out[a, 24], out[a, 25] = rt / divisor, dn / divisor
        for k in range(8):
            r, c = _ROWS[k + 4], _COLS[k + 4]
            out[a, 26 + k] = 1.0 if obs[a, r, c, 4] > 0 and obs[a, r, c, 5] > 0 else 0.0
