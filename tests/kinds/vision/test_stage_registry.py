"""The registered vision stage: its parameters are the policy's kernels, its faces agree."""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.errors import DtccError
from dtcc.ir.features import stage_for
from tests.kinds.vision.helpers import random_stage, recorded

PONG = "PongNoFrameskip-v4"


def test_scalar_and_vector_faces_equal_the_definition() -> None:
    stage = random_stage(3)
    params, inputs = stage.to_json(), stage.inputs()
    registered = stage_for("vision", inputs, params)
    frames = recorded(PONG, 40, seed=1)[::4]
    rows = np.asarray([f.reshape(-1) for f in frames], dtype=np.float64)
    want = [[float(c) for c in stage.coordinates(f)] for f in frames]
    reference = registered.scalar(inputs, params)
    assert [list(reference(tuple(r.tolist()))) for r in rows] == want
    assert registered.vector(inputs, rows, params).tolist() == want


def test_the_stage_checks_its_kernels() -> None:
    stage = random_stage(1)
    params = stage.to_json()
    with pytest.raises(DtccError, match="needs its kernels"):
        stage_for("vision", stage.inputs())
    with pytest.raises(DtccError, match="declares 2 inputs but 2 kernels"):
        stage_for("vision", stage.inputs()[:2], params)
    bad = {**params, "kernels": [params["kernels"][0][:74]]}
    with pytest.raises(DtccError, match=r"stage.kernels\[0\]"):
        stage_for("vision", stage.inputs()[:2], bad)
