"""Compiled pipelines take the raw frame and agree exactly with the numpy reference.

The reference is ``VisionStage.coordinates`` (the 75-tap integer definition) followed by
``dtcc.ir.interpret``; the emitted Python runs under ``python -I -S`` and the emitted C is
built with gcc's strictest C99 flags; both read the recorded frames' raw bytes.
"""

from __future__ import annotations

import ast

import numpy as np
import pytest

from dtcc.emit import render
from dtcc.errors import DtccError
from dtcc.ir.nodes import Tree
from dtcc.kinds.vision.pipeline import make_policy
from dtcc.kinds.vision.stage import VisionStage
from tests.kinds.vision.helpers import (
    colour_kernel,
    paddle_tree,
    pipeline,
    random_stage,
    recorded,
    reference,
    run_c,
    run_python,
)

PONG = "PongNoFrameskip-v4"


def _paddle_pipeline() -> object:
    # kernel 0: the green paddle; kernel 1: the white ball (and walls, the first maximum).
    kernels = np.stack([colour_kernel((-1.0, 1.0, -1.0)), colour_kernel((0.3, 0.3, 0.3))])
    tree: Tree = paddle_tree()
    return make_policy(VisionStage(kernels), tree, PONG, ("NOOP", "FIRE", "RIGHT", "LEFT"),
                       {}, {})


def _pong_cases(n: int, m: int) -> list[tuple[object, tuple[np.ndarray, ...], list[str]]]:
    """A random pipeline on ``n`` recorded Pong frames, the paddle tracker on ``m``."""
    cases = []
    for policy, count in ((pipeline(PONG, random_stage(7)), n), (_paddle_pipeline(), m)):
        frames = recorded(PONG, 1000, seed=1)[:count]
        want = reference(policy, frames, dense=count <= 200)  # type: ignore[arg-type]
        assert len(set(want)) > 10  # the frames exercise many coordinates and actions
        cases.append((policy, frames, want))
    return cases


@pytest.mark.e2e
@pytest.mark.c_lang
def test_c_agrees_with_the_reference_on_1000_pong_frames() -> None:
    for policy, frames, want in _pong_cases(1000, 200):
        assert run_c(render(policy, "c", "pong"), "pong", frames) == want  # type: ignore[arg-type]


@pytest.mark.e2e
def test_python_agrees_with_the_reference_on_pong_frames() -> None:
    for policy, frames, want in _pong_cases(80, 80):
        files = render(policy, "python", "pong")  # type: ignore[arg-type]
        ast.parse(files["pong.py"])
        assert "import" not in files["pong.py"]  # standard library only: not even that
        assert run_python(files, "pong", frames) == want


@pytest.mark.slow
@pytest.mark.e2e
def test_python_agrees_with_the_reference_on_1000_pong_frames() -> None:
    for policy, frames, want in _pong_cases(1000, 1000):
        assert run_python(render(policy, "python", "pong"), "pong", frames) == want  # type: ignore[arg-type]


@pytest.mark.e2e
@pytest.mark.c_lang
@pytest.mark.parametrize("game", ["BowlingNoFrameskip-v4", "BoxingNoFrameskip-v4"])
def test_python_and_c_agree_on_bowling_and_boxing_frames(game: str) -> None:
    frames = recorded(game, 200, seed=2)
    policy = pipeline(game, random_stage(3), tree_seed=4)
    want = reference(policy, frames)
    assert run_c(render(policy, "c", "p"), "p", frames) == want
    assert run_python(render(policy, "python", "p"), "p", frames[::20]) == want[::20]


def test_a_pipeline_policy_round_trips_and_bad_stages_fail_with_one_line(tmp_path) -> None:
    from dtcc.policy import load

    policy = pipeline(PONG, random_stage(1))
    path = policy.save(tmp_path / "p.policy.json")
    assert load(path).stage == policy.stage
    import json

    doc = json.loads(path.read_text())
    doc["stage"]["kernels"][1] = doc["stage"]["kernels"][1][:10]
    path.write_text(json.dumps(doc))
    with pytest.raises(DtccError, match=r"stage.kernels\[1\]: holds 10 integers"):
        load(path)
    doc["stage"]["kernels"] = doc["stage"]["kernels"][:1]
    path.write_text(json.dumps(doc))
    with pytest.raises(DtccError, match="declares 4 inputs but 1 kernels"):
        load(path)
    doc["stage"]["kernels"][0] = [40000] * 75
    path.write_text(json.dumps(doc))
    with pytest.raises(DtccError, match=r"stage.kernels\[0\]\[0\]"):
        load(path)


def test_the_rule_sheet_shows_each_kernel_the_example_frame_and_the_tree() -> None:
    sheet = render(_paddle_pipeline(), "markdown", "pong")["pong.md"]  # type: ignore[arg-type]
    assert sheet.count("![kernel ") == 2 and "![example frame](data:image/png;base64," in sheet
    assert "kernel 0 at (x 8" in sheet  # the paddle's column (82 or 83)
    assert "- if `kernel1_y < kernel0_y`:" in sheet and "do **RIGHT** (action 2)" in sheet
    assert "complexity M of the tree" in sheet
