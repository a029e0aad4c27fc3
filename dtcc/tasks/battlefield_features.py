"""The 34 battlefield features of thesis Table 6.1, from magent2's raw 13×13×9 observation.

The stage has the three faces DESIGN.md asks of a feature stage: :func:`battlefield_features`
is the vectorised numpy face the training loop calls once per step for every live agent,
:func:`reference_features` is the plain-Python reference (one agent, one flat observation in
magent2's row, column, channel order) that the emitted Python and C are tested against, and
``templates/stages/battlefield.*`` print the same computation in each target. The stage is
registered as ``battlefield`` in ``dtcc.tasks.stages``, so ``dtcc.emit.render`` compiles a
team through the same entry point as any policy.

Every face computes the same doubles: observations are widened from float32 exactly, the
global densities are sums the reference takes left to right and numpy as a matrix product,
equal because every such sum of minimap cells is exact (see ``_densities``), and the local
densities are integer counts divided once. The
layout facts (channels, the 7×7 minimap bins, allies blocking) are in
``specs/battlefield.md``; two inputs one observation does not hold — the live allies and
the live enemies of the game — are explicit arguments of every face.
"""

from __future__ import annotations

from typing import Final

import numpy as np
from numpy.typing import NDArray

__all__ = ["BIN", "FEATURES", "N_FEATURES", "OBS_SHAPE", "battlefield_features",
           "numpy_features", "reference_features"]

Floats = NDArray[np.float64]

OBS_SHAPE: Final = (13, 13, 9)
"""magent2's minimap-mode view: rows, columns, channels; the agent sits at (6, 6)."""
BIN: Final = 7 / 80
"""One 7-cell minimap bin as a fraction of the 80-cell map (channels 7–8 hold x/80, y/80)."""
_CENTRE: Final = 6
_TWO: Final = ((-2, 0), (0, -2), (0, 2), (2, 0))  # above, left, right, below
_NEIGHBOURS: Final = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))

FEATURES: Final[tuple[tuple[str, str], ...]] = (
    ("o2a", "obstacle 2 squares above"), ("o2l", "obstacle 2 squares left"),
    ("o2r", "obstacle 2 squares right"), ("o2b", "obstacle 2 squares below"),
    ("o1al", "obstacle 1 square above-left"), ("o1a", "obstacle 1 square above"),
    ("o1ar", "obstacle 1 square above-right"), ("o1l", "obstacle 1 square left"),
    ("o1r", "obstacle 1 square right"), ("o1bl", "obstacle 1 square below-left"),
    ("o1b", "obstacle 1 square below"), ("o1br", "obstacle 1 square below-right"),
    ("ag_a", "allied global density above"), ("ag_l", "allied global density left"),
    ("ag_s", "allied global density same quadrant"), ("ag_r", "allied global density right"),
    ("ag_b", "allied global density below"),
    ("eg_a", "enemies global density above"), ("eg_l", "enemies global density left"),
    ("eg_s", "enemies global density same quadrant"),
    ("eg_r", "enemies global density right"), ("eg_b", "enemies global density below"),
    ("el_a", "enemies local density above"), ("el_l", "enemies local density left"),
    ("el_r", "enemies local density right"), ("el_b", "enemies local density below"),
    ("e_al", "enemy presence above-left"), ("e_a", "enemy presence above"),
    ("e_ar", "enemy presence above-right"), ("e_l", "enemy presence left"),
    ("e_r", "enemy presence right"), ("e_bl", "enemy presence below-left"),
    ("e_b", "enemy presence below"), ("e_br", "enemy presence below-right"),
)
"""(abbreviation, Table 6.1 words) per feature, in the table's order: the tree's x[0..33]."""
N_FEATURES: Final = len(FEATURES)

_INDEX = np.arange(13)
_MINIMAPS = [3, 6]
_NEAR_R = np.array([_CENTRE + dr for dr, _ in _TWO + _NEIGHBOURS])
_NEAR_C = np.array([_CENTRE + dc for _, dc in _TWO + _NEIGHBOURS])


def _bins(obs: NDArray[np.floating]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Each agent's own minimap bin (column bx from x, row by from y)."""
    xy = obs[:, 0, 0, 7:9].astype(np.float64) / BIN + 1e-4
    bins = np.clip(xy.astype(np.int64), 0, 12)
    return bins[:, 0], bins[:, 1]


def _region_masks() -> Floats:
    """``[by, bx]`` → the ``(4, 169)`` 0/1 masks of above, left, right, below that bin."""
    rows, cols = np.repeat(_INDEX, 13), np.tile(_INDEX, 13)
    masks = np.zeros((13, 13, 4, 169), dtype=np.float64)
    for by in range(13):
        for bx in range(13):
            masks[by, bx] = [rows < by, cols < bx, cols > bx, rows > by]
    return masks


_MASKS: Final = _region_masks()
_LOCAL: Final = _MASKS[_CENTRE, _CENTRE].T.copy()
"""``(169, 4)``: view rows 0–5, columns 0–5, columns 7–12, rows 7–12 (local densities)."""


def _densities(obs: NDArray[np.floating], bx: NDArray[np.int64], by: NDArray[np.int64],
               allies: Floats) -> Floats:
    """Above, left, same, right, below of both minimaps: ``(n, 2, 5)``.

    The own bin is cleaned (its marker, and for the own team its own share, removed,
    clipped at 0); it lies in none of the four half-planes, so those are sums of raw cells
    only, taken here as one masked matrix product. The reference sums left to right;
    both give the same double because every such sum is exact: magent2's minimap cells are
    float32 fractions of at most 12 live agents (>= 1/12, so multiples of 2**-27) or 0,
    and their totals stay below 2**9, well inside a double's 53 bits (the tests check the
    two faces bit for bit on recorded observations).
    """
    n = len(obs)
    grid = obs[:, :, :, _MINIMAPS].reshape(n, 169, 2).astype(np.float64)
    sums = np.matmul(_MASKS[by, bx], grid)  # (n, 4, 2)
    own = np.stack([1.0 + 1.0 / allies, np.ones(n)], axis=1)
    out = np.empty((n, 2, 5), dtype=np.float64)
    out[:, :, 2] = np.maximum(grid[np.arange(n), by * 13 + bx, :] - own, 0.0)
    out[:, :, 0], out[:, :, 1] = sums[:, 0, :], sums[:, 1, :]
    out[:, :, 3], out[:, :, 4] = sums[:, 2, :], sums[:, 3, :]
    return out


def battlefield_features(observations: NDArray[np.floating], allies: NDArray[np.integer],
                         enemies: NDArray[np.integer]) -> Floats:
    """The ``(n, 34)`` features of ``n`` agents' ``(n, 13, 13, 9)`` observations.

    The numba loop of ``dtcc.tasks.battlefield_kernel`` where numba is installed (the ``marl``
    extra brings it), else :func:`numpy_features`; both give the same doubles.

    Args:
        observations: Raw magent2 observations (float32 is widened exactly).
        allies: Live agents of each agent's own team, itself included (the share removed
            from its own bin).
        enemies: Live agents of the other team (the divisor of the local densities).
    """
    if _KERNEL is None:
        return numpy_features(observations, allies, enemies)
    obs = np.ascontiguousarray(observations)
    out = np.empty((len(obs), N_FEATURES), dtype=np.float64)
    _KERNEL(obs, np.asarray(allies, dtype=np.int64), np.asarray(enemies, dtype=np.int64),
            BIN, out)
    return out


def numpy_features(observations: NDArray[np.floating], allies: NDArray[np.integer],
                   enemies: NDArray[np.integer]) -> Floats:
    """:func:`battlefield_features` as array operations over all agents at once."""
    obs = np.asarray(observations)
    n = len(obs)
    out = np.empty((n, N_FEATURES), dtype=np.float64)
    if n == 0:
        return out
    near = obs[:, _NEAR_R, _NEAR_C, :]
    out[:, :12] = (near[:, :, 0] > 0) | ((near[:, :, 1] > 0) & (near[:, :, 2] > 0))
    foe = (obs[:, :, :, 4] > 0) & (obs[:, :, :, 5] > 0)
    bx, by = _bins(obs)
    mates = np.maximum(np.asarray(allies, dtype=np.float64), 1.0)
    out[:, 12:22] = _densities(obs, bx, by, mates).reshape(n, 10)
    divisor = np.maximum(np.asarray(enemies, dtype=np.float64), 1.0)
    counts = np.matmul(foe.reshape(n, 169).astype(np.float64), _LOCAL)  # exact integers
    out[:, 22:26] = counts / divisor[:, None]
    out[:, 26:] = foe[:, _NEAR_R[4:], _NEAR_C[4:]]
    return out


try:
    from dtcc.tasks.battlefield_kernel import features_into as _KERNEL
except ImportError:  # numba absent: the numpy face
    _KERNEL = None


def reference_features(obs: list[float], allies: int, enemies: int) -> list[float]:
    """One agent's 34 features from its flat observation (index ``(r*13 + c)*9 + ch``).

    Written for obviousness: the emitted code follows it line for line.
    """
    def at(r: int, col: int, ch: int) -> float:
        return float(obs[(r * 13 + col) * 9 + ch])

    def blocked(r: int, col: int) -> float:
        return 1.0 if at(r, col, 0) > 0 or (at(r, col, 1) > 0 and at(r, col, 2) > 0) else 0.0

    def foe(r: int, col: int) -> bool:
        return at(r, col, 4) > 0 and at(r, col, 5) > 0

    c = _CENTRE
    out = [blocked(c + dr, c + dc) for dr, dc in _TWO + _NEIGHBOURS]
    bx = min(max(int(at(0, 0, 7) / BIN + 1e-4), 0), 12)
    by = min(max(int(at(0, 0, 8) / BIN + 1e-4), 0), 12)
    for channel, own in ((3, 1.0 + 1.0 / max(float(allies), 1.0)), (6, 1.0)):
        grid = [[at(r, col, channel) for col in range(13)] for r in range(13)]
        grid[by][bx] = max(grid[by][bx] - own, 0.0)
        rows = [_left_to_right(grid[r]) for r in range(13)]
        cols = [_left_to_right([grid[r][col] for r in range(13)]) for col in range(13)]
        out += [_left_to_right(rows[:by]), _left_to_right(cols[:bx]), grid[by][bx],
                _left_to_right(cols[bx + 1:]), _left_to_right(rows[by + 1:])]
    counts = [0, 0, 0, 0]
    for r in range(13):
        for col in range(13):
            if foe(r, col):
                for k, inside in enumerate((r < c, col < c, col > c, r > c)):
                    counts[k] += inside
    divisor = max(float(enemies), 1.0)
    out += [k / divisor for k in counts]
    out += [1.0 if foe(c + dr, c + dc) else 0.0 for dr, dc in _NEIGHBOURS]
    return out


def _left_to_right(values: list[float]) -> float:
    total = 0.0
    for v in values:
        total += v
    return total
