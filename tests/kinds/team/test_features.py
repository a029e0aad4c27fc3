"""The 34 features on real magent2 observations: vectorised ≡ reference ≡ a hand count."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from dtcc.tasks.battlefield import ACTIONS, BATTLEFIELD
from dtcc.tasks.battlefield_features import (
    N_FEATURES,
    battlefield_features,
    numpy_features,
    reference_features,
)


def _hand(obs: np.ndarray, allies: int, enemies: int) -> list[float]:
    """Table 6.1 written out independently, cell by cell, from specs/battlefield.md."""
    def obstacle(r: int, c: int) -> float:
        return float(obs[r, c, 0] > 0 or (obs[r, c, 1] > 0 and obs[r, c, 2] > 0))

    def enemy(r: int, c: int) -> bool:
        return bool(obs[r, c, 4] > 0 and obs[r, c, 5] > 0)

    two = [obstacle(4, 6), obstacle(6, 4), obstacle(6, 8), obstacle(8, 6)]
    ring = [(5, 5), (5, 6), (5, 7), (6, 5), (6, 7), (7, 5), (7, 6), (7, 7)]
    bx = int(float(obs[0, 0, 7]) / (7 / 80) + 1e-4)
    by = int(float(obs[0, 0, 8]) / (7 / 80) + 1e-4)
    dens = []
    for channel, own in ((3, 1 + 1 / allies), (6, 1.0)):
        m = obs[:, :, channel].astype(np.float64)
        m[by, bx] = max(m[by, bx] - own, 0.0)
        dens += [math.fsum(m[:by, :].ravel()), math.fsum(m[:, :bx].ravel()), m[by, bx],
                 math.fsum(m[:, bx + 1:].ravel()), math.fsum(m[by + 1:, :].ravel())]
    live = [(r, c) for r in range(13) for c in range(13) if enemy(r, c)]
    local = [sum(r < 6 for r, _ in live) / enemies, sum(c < 6 for _, c in live) / enemies,
             sum(c > 6 for _, c in live) / enemies, sum(r > 6 for r, _ in live) / enemies]
    return [*two, *(obstacle(r, c) for r, c in ring), *dens, *local,
            *(float(enemy(r, c)) for r, c in ring)]


def test_names_follow_tables_6_1_and_6_2() -> None:
    assert len(BATTLEFIELD.inputs) == N_FEATURES == 34
    assert BATTLEFIELD.inputs[0].label == "obstacle 2 squares above"
    assert BATTLEFIELD.inputs[33].label == "enemy presence below-right"
    assert len(ACTIONS) == 21 and ACTIONS[6] == ("mn", "no action")
    assert ACTIONS[13][1] == "attack above-left" and ACTIONS[20][1] == "attack below-right"


@pytest.mark.parametrize("face", [battlefield_features, numpy_features])
def test_faces_agree_exactly_and_match_the_hand_count(recorded: list, face: Any) -> None:
    obs = np.stack([o for o, _, _ in recorded])
    allies = np.array([a for _, a, _ in recorded])
    enemies = np.array([e for _, _, e in recorded])
    vector = face(obs, allies, enemies)
    assert vector.shape == (len(recorded), 34)
    for row, (o, a, e) in zip(vector, recorded, strict=True):
        assert row.tolist() == reference_features(o.ravel().tolist(), a, e)
        np.testing.assert_allclose(row, _hand(o, a, e), rtol=0, atol=1e-12)
    assert ((vector >= 0) & (vector <= 1 + 1e-6)).all()  # float32 fractions sum to ~1
    assert vector[:, 12:22].any(axis=0).sum() >= 8  # the densities are really read


def test_the_training_loop_uses_the_numba_face() -> None:
    """The ``marl`` extra brings numba, so the fast face is the one the loop calls."""
    import dtcc.tasks.battlefield_features as stage
    from dtcc.tasks.battlefield_kernel import features_into

    assert stage._KERNEL is features_into


@pytest.mark.parametrize("face", [battlefield_features, numpy_features])
def test_a_placed_enemy_and_wall_are_seen(face: Any) -> None:
    obs = np.zeros((1, 13, 13, 9), dtype=np.float32)
    obs[0, :, :, 7], obs[0, :, :, 8] = 0.5, 0.25  # bin (x 5, y 2)
    obs[0, 5, 5, 4] = obs[0, 5, 5, 5] = 1.0  # a live enemy above-left
    obs[0, 6, 8, 0] = 1.0  # a wall two squares right
    obs[0, 7, 6, 1] = obs[0, 7, 6, 2] = 1.0  # an ally below: it blocks
    obs[0, 2, 5, 3] = 1.0 + 0.5  # own marker + own share (2 allies alive)
    obs[0, 0, 0, 3] = 0.5  # the other ally, in a bin above-left
    x = face(obs, np.array([2]), np.array([4]))[0]
    assert x[2] == 1.0 and x[10] == 1.0 and x[26] == 1.0
    assert x[22] == 0.25 and x[23] == 0.25 and x[24] == 0.0
    assert x[12] == 0.5 and x[13] == 0.5 and x[14] == 0.0 and x[15] == 0.0
    assert x[0] == x[1] == x[3] == 0.0
