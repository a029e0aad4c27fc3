"""Issue 25, item 1: the quick start solves its task on every seed, within a minute.

The figures are the published ones (``benchmarks/results/quick_cartpole.json``, written by
the README's command); the test fails if they stop meeting the bar or if the shipped config
is no longer the one they were measured with. The slow test re-runs one seed for real.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "examples" / "quick" / "cartpole.toml"
RESULTS = ROOT / "benchmarks" / "results" / "quick_cartpole.json"


def test_published_seeds_all_solve_with_the_shipped_config() -> None:
    data = json.loads(RESULTS.read_text())
    assert data["config_text"] == CONFIG.read_text(), "re-run the README's quick_runs command"
    seeds = [run["seed"] for run in data["runs"]]
    assert seeds == list(range(10))
    assert all(run["test_mean"] >= 475 for run in data["runs"]), data["runs"]
    assert all(run["seconds"] <= 60 for run in data["runs"])


@pytest.mark.slow
def test_one_unpublished_seed_solves(tmp_path: Path) -> None:
    out = tmp_path / "run"
    subprocess.run([sys.executable, "-m", "dtcc.cli", "evolve", str(CONFIG), "--seed", "11",
                    "--out", str(out), "--quiet"], check=True, cwd=ROOT)
    best = json.loads((out / "best.policy.json").read_text())
    assert best["metrics"]["test_mean"] >= 475
