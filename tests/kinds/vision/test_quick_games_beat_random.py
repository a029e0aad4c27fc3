"""Issue 26, item 1: the quick vision configs against random actions on seeds 0-2.

The figures are the published ones (``benchmarks/results/vision_quick.json``, written by the
README's ``vision_quick.py`` commands). The tests fail if a Bowling or Boxing seed stops
clearing its bar (random + 10 pins, random + 10), if quick Pong stops winning whole games
on two of its three seeds (its bar, random + 5, is met on those two only), if a run took
longer than the issue's 10 minutes, or if a shipped config is no longer the one the figures
were measured with. The slow test evolves quick Bowling on an unseen seed for real.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
RESULTS = ROOT / "benchmarks" / "results" / "vision_quick.json"
BARS = {"bowling": 10.0, "boxing": 10.0}
"""Games whose every published seed clears the issue's bar (Pong: + 5, on two seeds of three)."""
GAMES = ("bowling", "boxing", "pong")


def _config(game: str) -> Path:
    return ROOT / "examples" / "quick" / f"{game}.toml"


def _seeds(game: str) -> list[dict[str, object]]:
    return list(json.loads(RESULTS.read_text())["games"][game]["seeds"])


@pytest.mark.parametrize("game", GAMES)
def test_published_seeds_ran_the_shipped_config_within_ten_minutes(game: str) -> None:
    runs = _seeds(game)
    assert [run["seed"] for run in runs] == [0, 1, 2]
    assert all(run["config_text"] == _config(game).read_text() for run in runs), \
        f"re-run the README's vision_quick.py command for {game}"
    assert all(float(run["evolve_seconds"]) <= 600 for run in runs)  # type: ignore[arg-type]


@pytest.mark.parametrize("game", sorted(BARS))
def test_every_published_seed_clears_its_bar(game: str) -> None:
    for run in _seeds(game):
        pipeline, random = run["pipeline"], run["random"]
        assert isinstance(pipeline, dict) and isinstance(random, dict)
        assert pipeline["mean"] - random["mean"] >= BARS[game], run["seed"]
        assert run["margin"] == round(pipeline["mean"] - random["mean"], 3)


@pytest.mark.parametrize("game", GAMES)
def test_the_margin_in_standard_errors_is_the_difference_over_its_error(game: str) -> None:
    for run in _seeds(game):
        pipeline, random = run["pipeline"], run["random"]
        assert isinstance(pipeline, dict) and isinstance(random, dict)
        se = math.sqrt((pipeline["std"] ** 2 + random["std"] ** 2) / pipeline["episodes"])
        assert pipeline["episodes"] == random["episodes"] == 100
        assert run["margin_se"] == pytest.approx(run["margin"] / se, abs=0.01)  # type: ignore[operator]


def test_quick_pong_wins_whole_games_on_two_published_seeds() -> None:
    scores = [run["pipeline"]["mean"] for run in _seeds("pong")]  # type: ignore[index]
    assert sorted(scores)[1:] == [21.0, 21.0], scores


@pytest.mark.slow
def test_quick_bowling_beats_random_on_an_unpublished_seed(tmp_path: Path) -> None:
    out = tmp_path / "run"
    subprocess.run([sys.executable, "-m", "dtcc.cli", "evolve", str(_config("bowling")),
                    "--seed", "3", "--out", str(out), "--quiet"], check=True, cwd=ROOT)
    done = subprocess.run([sys.executable, "-m", "dtcc.cli", "test",
                           str(out / "best.policy.json"), "--json", "--episodes", "1",
                           "--max-steps", "10000"], check=True, capture_output=True, text=True)
    random = _seeds("bowling")[0]["random"]
    assert isinstance(random, dict)
    assert json.loads(done.stdout)["mean"] >= random["mean"] + BARS["bowling"]
