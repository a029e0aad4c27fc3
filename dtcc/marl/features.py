"""The 34 battlefield features of thesis Table 6.1, from magent2's raw 13×13×9 observation.

The stage has the three faces DESIGN.md asks of a feature stage: :func:`battlefield_features`
is the vectorised numpy face the training loop calls once per step for every live agent,
:func:`reference_features` is the plain-Python reference (one agent, one flat observation in
magent2's row, column, channel order) that the emitted Python and C are tested against, and
``dtcc.marl.emit`` prints the same computation in each target.

Every face computes the same doubles: observations are widened from float32 exactly, the
global densities are sums taken cell by cell in row-major order (numpy's ``cumsum`` is
sequential, unlike ``sum``), and the local densities are integer counts divided once. The
layout facts (channels, the 7×7 minimap bins, allies blocking) are in
``specs/battlefield.md``; two inputs one observation does not hold — the live allies and
the live enemies of the game — are explicit arguments of every face.
"""

from __future__ import annotations

from typing import Final

import numpy as np
from numpy.typing import NDArray

__all__ = ["BIN", "FEATURES", "N_FEATURES", "OBS_SHAPE", "battlefield_features",
           "reference_features"]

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


def _sequential(values: Floats) -> Floats:
    """Left-to-right sum over the last axis (numpy's ``sum`` is pairwise: other bits)."""
    total = values[..., 0].copy()
    for k in range(1, values.shape[-1]):
        total += values[..., k]
    return total


def _densities(obs: NDArray[np.floating], bx: NDArray[np.int64], by: NDArray[np.int64],
               allies: Floats) -> Floats:
    """Above, left, same, right, below of both cleaned minimaps: ``(n, 2, 5)``.

    Cleaning removes the agent's own marker (and, for its team, its own share) from its bin,
    clipped at 0. Row totals (columns summed left to right) are summed top to bottom for
    above/below, column totals (rows summed top to bottom) left to right for left/right.
    Masked-out lines are multiplied by 0 (values are finite and >= 0, so exactly 0), so
    every sum is the reference's to the last bit.
    """
    n = len(obs)
    grid = np.moveaxis(obs[:, :, :, _MINIMAPS], 3, 1).astype(np.float64)  # (n, 2, 13, 13)
    agents = np.arange(n)
    own = np.stack([1.0 + 1.0 / allies, np.ones(n)], axis=1)
    grid[agents, :, by, bx] = np.maximum(grid[agents, :, by, bx] - own, 0.0)
    rows = _sequential(grid)
    cols = _sequential(np.swapaxes(grid, 2, 3))
    lines = np.stack([rows, cols, cols, rows], axis=2)  # (n, 2, 4, 13)
    masks = np.stack([_INDEX < by[:, None], _INDEX < bx[:, None], _INDEX > bx[:, None],
                      _INDEX > by[:, None]], axis=1)[:, None, :, :]
    sums = _sequential(lines * masks)
    out = np.empty((n, 2, 5), dtype=np.float64)
    out[:, :, :2], out[:, :, 3:] = sums[:, :, :2], sums[:, :, 2:]
    out[:, :, 2] = grid[agents, :, by, bx]
    return out


def battlefield_features(observations: NDArray[np.floating], allies: NDArray[np.integer],
                         enemies: NDArray[np.integer]) -> Floats:
    """The ``(n, 34)`` features of ``n`` agents' ``(n, 13, 13, 9)`` observations.

    Args:
        observations: Raw magent2 observations (float32 is widened exactly).
        allies: Live agents of each agent's own team, itself included (the share removed
            from its own bin).
        enemies: Live agents of the other team (the divisor of the local densities).
    """
    obs = np.asarray(observations)
    n = len(obs)
    out = np.empty((n, N_FEATURES), dtype=np.float64)
    if n == 0:
        return out
    c = _CENTRE
    near = obs[:, _NEAR_R, _NEAR_C, :]
    out[:, :12] = (near[:, :, 0] > 0) | ((near[:, :, 1] > 0) & (near[:, :, 2] > 0))
    foe = (obs[:, :, :, 4] > 0) & (obs[:, :, :, 5] > 0)
    bx, by = _bins(obs)
    mates = np.maximum(np.asarray(allies, dtype=np.float64), 1.0)
    out[:, 12:22] = _densities(obs, bx, by, mates).reshape(n, 10)
    divisor = np.maximum(np.asarray(enemies, dtype=np.float64), 1.0)
    per_row, per_col = foe.sum(axis=2), foe.sum(axis=1)
    counts = np.stack([per_row[:, :c].sum(axis=1), per_col[:, :c].sum(axis=1),
                       per_col[:, c + 1:].sum(axis=1), per_row[:, c + 1:].sum(axis=1)],
                      axis=1).astype(np.float64)
    out[:, 22:26] = counts / divisor[:, None]
    out[:, 26:] = foe[:, _NEAR_R[4:], _NEAR_C[4:]]
    return out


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
