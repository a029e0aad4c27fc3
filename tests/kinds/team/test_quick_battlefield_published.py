"""Issue 24, item 6: what the README says of the quick Battlefield config is what was measured.

The figures are the published ones (``benchmarks/results/marl_quick.json``, written by the
README's ``marl_quick.py --write``). The test fails if the shipped config is no longer the
one they were measured with, if a seed's run took longer than the issue's 10 minutes, or if
a seed's team stops killing more than a random blue team on the same 100 test episodes.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[3]
CONFIG = ROOT / "examples" / "quick" / "battlefield.toml"
RESULTS = ROOT / "benchmarks" / "results" / "marl_quick.json"


def _published() -> dict[str, Any]:
    return dict(json.loads(RESULTS.read_text()))


def test_published_seeds_were_run_with_the_shipped_config() -> None:
    data = _published()
    assert data["config_text"] == CONFIG.read_text(), "re-run the README's marl_quick.py --write"
    assert [run["seed"] for run in data["runs"]] == data["seeds"] == [0, 1, 2]
    assert data["generations"] is None  # the config's own budget, not an override


def test_every_seed_ran_within_ten_minutes_and_beats_random() -> None:
    data = _published()
    for run in data["runs"]:
        assert run["evolve_seconds"] <= 600, run["seed"]
        assert run["team"]["kills_mean"] > data["random"]["kills_mean"], run["seed"]
        assert run["kills_margin_se"] > 3, run["seed"]
    assert data["kills_mean_per_seed"] == [run["team"]["kills_mean"] for run in data["runs"]]
