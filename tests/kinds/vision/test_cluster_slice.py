"""The Table 5.1 slice that benchmarks/vision_cluster.py times is Table 5.1 but for its size."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

from dtcc.kinds.vision.config import load_vision_config

ROOT = Path(__file__).resolve().parents[3]


def _bench() -> ModuleType:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        spec = importlib.util.spec_from_file_location("vision_cluster",
                                                      ROOT / "benchmarks" / "vision_cluster.py")
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))


@pytest.mark.parametrize("game", ["pong", "bowling", "boxing"])
def test_the_slice_changes_only_its_size_skipping_and_test(game: str, tmp_path: Path) -> None:
    path, generations = _bench()._slice_config(game, 10, tmp_path)
    full = load_vision_config(ROOT / "examples" / f"{game}.toml")
    cut = load_vision_config(path)
    assert generations == full.run.generations == 100
    assert (cut.vision.population, cut.tree.population) == (10, 10)
    assert not cut.clustering.enabled and full.clustering.enabled
    assert (cut.test.episodes, cut.test.max_steps) == (1, 100)
    assert cut.task == full.task and cut.fitness == full.fitness
    assert cut.vision.sigma == full.vision.sigma and cut.tree.max_depth == full.tree.max_depth


def test_the_estimate_is_generations_times_rounds_of_pairs() -> None:
    hours = _bench().estimate(1.0, 100)
    # 2 500 pairs on 70 workers: 36 rounds; 1 475 (41 % skipped): 22 rounds of 1 s each.
    assert hours["no_skipping"]["70"] == pytest.approx(100 * 36 / 3600, abs=0.01)
    assert hours["thesis_skipping"]["70"] == pytest.approx(100 * 22 / 3600, abs=0.01)
    assert hours["no_skipping"]["10"] == pytest.approx(100 * 250 / 3600, abs=0.01)
