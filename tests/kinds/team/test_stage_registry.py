"""The registered battlefield stage: its training and reference faces agree bit for bit.

A raw row of the registered stage is the flat 13 x 13 x 9 view followed by the two game
counts (live allies, live enemies); ``vector`` (numba or numpy) and ``scalar`` (the
reference) must give the same doubles as ``reference_features`` on recorded observations,
and a team renders through the one ``dtcc.emit.render``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dtcc.errors import DtccError
from dtcc.ir.features import stage_for
from dtcc.kinds.team.team import load_team
from dtcc.tasks.battlefield import BATTLEFIELD
from dtcc.tasks.battlefield_features import reference_features


def _rows(recorded: list) -> np.ndarray:
    return np.asarray([[*obs.ravel().astype(np.float64), allies, enemies]
                       for obs, allies, enemies in recorded])


def test_vector_and_scalar_faces_equal_the_reference(recorded: list) -> None:
    stage = stage_for("battlefield", BATTLEFIELD.inputs)
    rows = _rows(recorded)
    fast = stage.vector(BATTLEFIELD.inputs, rows)
    reference = stage.scalar(BATTLEFIELD.inputs)
    for row, got, (obs, allies, enemies) in zip(rows, fast, recorded, strict=True):
        want = reference_features(obs.ravel().tolist(), allies, enemies)
        assert got.tolist() == want
        assert list(reference(tuple(row.tolist()))) == want


def test_the_stage_refuses_other_inputs_and_parameters() -> None:
    with pytest.raises(DtccError, match="gives 34 features, not 3"):
        stage_for("battlefield", BATTLEFIELD.inputs[:3])
    with pytest.raises(DtccError, match="takes no parameters"):
        stage_for("battlefield", BATTLEFIELD.inputs, {"kind": "battlefield"})


def test_a_team_deploys_through_the_registered_stage(team_file: Path) -> None:
    deployment = load_team(team_file).deployment()
    assert deployment.stage == "battlefield" and deployment.team
    assert len(deployment.members) == 12
    assert deployment.block().template == "stages/battlefield"
