"""Issue 26, item 1 for Boxing: the quick config beats random actions by ≥ 10 on seeds 0-2.

The figures are the published ones (``benchmarks/results/vision_quick.json``, written by the
README's ``vision_quick.py --games boxing --seeds 0 1 2`` command); the test fails if a seed
stops clearing the bar, if a run took longer than the issue's 10 minutes, or if the shipped
config is no longer the one the figures were measured with.
"""

from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
CONFIG = ROOT / "examples" / "quick" / "boxing.toml"
RESULTS = ROOT / "benchmarks" / "results" / "vision_quick.json"


def _seeds() -> list[dict[str, object]]:
    return list(json.loads(RESULTS.read_text())["games"]["boxing"]["seeds"])


def test_published_boxing_seeds_were_run_with_the_shipped_config() -> None:
    runs = _seeds()
    assert [run["seed"] for run in runs] == [0, 1, 2]
    assert all(run["config_text"] == CONFIG.read_text() for run in runs), \
        "re-run the README's vision_quick.py --games boxing command"


def test_every_published_boxing_seed_beats_random_by_ten_within_ten_minutes() -> None:
    for run in _seeds():
        pipeline, random = run["pipeline"], run["random"]
        assert isinstance(pipeline, dict) and isinstance(random, dict)
        assert pipeline["mean"] - random["mean"] >= 10, run["seed"]
        assert run["margin"] == round(pipeline["mean"] - random["mean"], 3)
        assert float(run["evolve_seconds"]) <= 600, run["seed"]  # type: ignore[arg-type]
