"""``dtcc test --noise`` (a curve over σ) and ``--horizon`` (a longer time limit), recorded."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.emit import render
from dtcc.policy import load
from dtcc.review.robustness import parse_sigmas

CARTPOLE = Path(__file__).parents[1] / "data" / "quick_cartpole.policy.json"
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture()
def policy(tmp_path: Path) -> Path:
    target = tmp_path / "p.policy.json"
    shutil.copy(CARTPOLE, target)
    return target


@pytest.mark.e2e
def test_noise_curve_table_png_and_rule_sheet(policy: Path, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    figure = tmp_path / "noise.png"
    assert main(["test", str(policy), "--noise", "0,0.3", "--episodes", "3", "--plot",
                 str(figure), "--record", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [p["sigma"] for p in data["noise"]] == [0.0, 0.3]
    assert figure.read_bytes().startswith(PNG)
    assert main(["test", str(policy), "--episodes", "3", "--json"]) == 0
    plain = json.loads(capsys.readouterr().out)
    assert data["noise"][0]["mean"] == plain["mean"]  # σ = 0 is the plain test
    assert data["noise"][1]["mean"] < plain["mean"]  # this tree is not robust to σ = 0.3
    sheet = render(load(policy), "markdown")["policy.md"]
    assert "| 0.3 |" in sheet and f"]({figure.name})" in sheet


@pytest.mark.e2e
def test_horizon_lifts_the_time_limit(policy: Path, tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    figure = tmp_path / "horizon.png"
    assert main(["test", str(policy), "--horizon", "1000", "--episodes", "2", "--plot",
                 str(figure), "--record", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["steps"] == 1000 and data["episodes"] == 2
    assert 500 < data["mean"] <= 1000  # past CartPole-v1's own 500-step limit
    assert figure.read_bytes().startswith(PNG)
    assert load(policy).metrics["horizon"]["steps"] == 1000
    assert "Long horizon" in render(load(policy), "markdown")["policy.md"]


def test_sigma_lists_are_checked() -> None:
    assert parse_sigmas("0, 0.01,0.02") == [0.0, 0.01, 0.02]
    for bad in ("", "-1", "0,nan", "x"):
        with pytest.raises(ValueError):
            parse_sigmas(bad)
    assert main(["test", str(CARTPOLE), "--noise", "0,-0.1"]) == 2


@pytest.mark.e2e
def test_decision_regions_png_and_rule_sheet(policy: Path, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    figure = tmp_path / "regions.png"
    # The tree reads all four inputs: a pair must be chosen.
    assert main(["test", str(policy), "--regions", "--episodes", "2"]) == 2
    assert main(["test", str(policy), "--regions", "--inputs", "theta,omega", "--episodes", "2",
                 "--plot", str(figure), "--record"]) == 0
    assert "visited states" in capsys.readouterr().out
    assert figure.read_bytes().startswith(PNG)
    sheet = render(load(policy), "markdown")["policy.md"]
    assert f"![decision regions]({figure.name})" in sheet
