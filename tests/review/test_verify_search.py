"""Before ``verify`` says "unknown" it searches where violations hide (issue 25, item 7b).

Two policies the LP cannot decide (CartPole's v and ω are unbounded, so an oblique test
over them has no rounding margin; ``x * x`` is not linear) and whose violations the old
search, magnitudes spread over the whole box, missed on most seeds: a sliver 1e-7 wide
beside a hyperplane, and a window inside the assumed region. The search now tries the
region's vertices, points beside every hyperplane of the tree and the assumptions, and
seeded samples inside the assumed region and each undecided path's region, and says how
many observations it tried.
"""

from __future__ import annotations

import json

import pytest

from dtcc.cli import main
from dtcc.ir.parse import parse
from dtcc.ir.program import Outputs, Program
from dtcc.ir.walk import leaves
from dtcc.policy import LeafStats, Policy
from dtcc.review import verify
from dtcc.tasks import get_task

SLIVER = ("if 0.37 * v + 0.61 * omega > 0.53 then (if 0.37 * v + 0.61 * omega < 0.5300001 "
          "then action(0) else action(1)) else action(1)")
WINDOW = "if x * x > 22.2 then (if x * x < 22.3 then action(0) else action(1)) else action(1)"
NEVER = "if x * x < -1 then action(0) else action(1)"


def _policy(text: str) -> Policy:
    task = get_task("CartPole-v1")
    tree = parse(text, task.signature)
    program = Program(task.inputs, tree, Outputs("discrete", task.actions), task_id=task.id)
    return Policy(program, {leaf.id: LeafStats(action=leaf.output.k)  # type: ignore[union-attr]
                            for leaf in leaves(tree)})


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_a_sliver_beside_a_hyperplane_is_found(seed: int) -> None:
    result = verify(_policy(SLIVER), ["theta > 0.1"], "action == push_right", confirm=False,
                    seed=seed)
    assert result.verdict == "fails" and result.counterexample is not None
    x, v, theta, omega = result.counterexample
    assert theta > 0.1 and 0.53 < 0.37 * v + 0.61 * omega < 0.5300001


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_a_window_inside_the_assumed_region_is_found(seed: int) -> None:
    result = verify(_policy(WINDOW), ["x > 4.7"], "action == push_right", confirm=False,
                    seed=seed)
    assert result.verdict == "fails" and result.counterexample is not None
    assert 22.2 < result.counterexample[0] ** 2 < 22.3


def test_unknown_reports_every_point_tried(capsys: pytest.CaptureFixture[str]) -> None:
    result = verify(_policy(NEVER), [], "action == push_right", confirm=False, search=300)
    assert result.verdict == "unknown" and result.tried is not None
    assert set(result.tried) == {"vertices", "hyperplanes", "samples"}
    assert result.tried["vertices"] == 16  # the corners of CartPole's four bounds
    assert result.tried["samples"] == 300
    assert result.searched == sum(result.tried.values())
    path = "never.policy.json"
    _policy(NEVER).save(path)
    assert main(["verify", path, "--expect", "action == push_right", "--search", "300"]) == 3
    text = capsys.readouterr().out
    assert f"no counterexample in {result.searched} observations tried" in text
    assert "16 vertices" in text and "300 seeded samples" in text
    assert main(["verify", path, "--expect", "action == push_right", "--search", "300",
                 "--json"]) == 3
    assert json.loads(capsys.readouterr().out)["tried"] == result.tried


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path: object, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # type: ignore[arg-type]
