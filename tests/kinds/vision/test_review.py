"""The review tools on a vision pipeline: its tree over the kernels' coordinates, in [0, 91]."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.policy import load
from tests.kinds.vision.test_cli import CONFIG


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("pipeline")
    config = folder / "tiny.toml"
    config.write_text(CONFIG.format(out=folder / "run"))
    assert main(["evolve", str(config), "--quiet"]) == 0
    return folder / "run" / "best.policy.json"


def test_inspect_explain_and_verify_read_the_coordinates(
        pipeline: Path, capsys: pytest.CaptureFixture[str]) -> None:
    n = len(load(pipeline).program.inputs)
    assert main(["inspect", str(pipeline), "--json"]) == 0
    assert "complexity_M" in json.loads(capsys.readouterr().out)
    coordinates = [str(10.0 * (i + 1)) for i in range(n)]
    assert main(["explain", str(pipeline), *coordinates, "--json"]) == 0
    answer = json.loads(capsys.readouterr().out)["answer"]
    status = main(["verify", str(pipeline), "--expect", f"action == {answer}", "--json"])
    result = json.loads(capsys.readouterr().out)
    assert result["box"] == [[0.0, 91.0]] * n
    if status == 1:
        assert all(0.0 <= v <= 91.0 for v in result["counterexample"])
        assert result["answer"] != answer
    else:
        assert status == 0


def test_review_tools_refuse_an_agent_for_a_pipeline(
        pipeline: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["inspect", str(pipeline), "--agent", "blue_0"]) == 2
    assert "applies to team files" in capsys.readouterr().err


def test_options_a_pipeline_cannot_honour_are_one_line(
        pipeline: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for option in (["--noise", "0.1"], ["--regions"], ["--max-cycles", "5"]):
        assert main(["test", str(pipeline), *option]) == 2
        err = capsys.readouterr().err.strip()
        assert "not apply to vision pipelines" in err and "\n" not in err
