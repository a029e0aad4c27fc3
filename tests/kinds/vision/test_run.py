"""The vision run kind through the run framework: log, checkpoint, resume, workers, outputs."""

from __future__ import annotations

import csv
import json
from dataclasses import replace
from pathlib import Path

import pytest

from dtcc.errors import ConfigError
from dtcc.kinds.vision.config import VisionConfig, from_dict, load_vision_config
from dtcc.kinds.vision.finish import finish_pipeline
from dtcc.kinds.vision.pipeline import pipeline_parts
from dtcc.kinds.vision.run import evolve_pipeline, make_pairs
from dtcc.policy import load
from dtcc.run import RunDir
from dtcc.run.seeds import generator
from tests.runs import checkpoint_log

TINY = {"task": {"kind": "vision", "env": "PongNoFrameskip-v4", "max_steps": 40},
        "vision": {"population": 4}, "tree": {"population": 4, "tournament": 2},
        "fitness": {"episodes": 1, "pairing": "all"},
        "clustering": {"vision_samples": 8, "tree_samples": 20, "record_steps": 60,
                       "eps_vision": 30.0, "eps_tree": 4.0},
        "test": {"episodes": 2, "max_steps": 40}, "run": {"generations": 2}}


def _config(**run: object) -> VisionConfig:
    config = from_dict(TINY)
    return replace(config, run=replace(config.run, **run))


def _state(path: Path) -> dict[str, object]:
    data = json.loads((path / "checkpoint.json").read_text())
    return {"state": data["state"], "log": [{k: v for k, v in r.items() if k != "seconds"}
                                            for r in checkpoint_log(path / "checkpoint.json")]}


def test_resume_equals_uninterrupted_and_the_log_has_figure_5_5s_columns(
        tmp_path: Path) -> None:
    whole = evolve_pipeline(_config(), RunDir(tmp_path / "whole"))
    assert whole.finished and whole.best is not None
    evolve_pipeline(_config(generations=1), RunDir(tmp_path / "part"))
    resumed = evolve_pipeline(_config(), RunDir(tmp_path / "part"), resume=True)
    assert resumed.finished
    assert _state(tmp_path / "part") == _state(tmp_path / "whole")
    rows = list(csv.DictReader((tmp_path / "whole" / "log.csv").open()))
    assert len(rows) == 3
    for row in rows:
        assert int(row["pairs"]) == 16  # every kernel set meets every tree
        assert 1 <= int(row["evaluations"]) <= 16
        assert float(row["saved_share"]) == pytest.approx(1 - int(row["evaluations"]) / 16)
    assert float(rows[1]["eps_vision"]) == pytest.approx(30.0 * 0.98)
    assert "cma" in json.loads((tmp_path / "whole" / "checkpoint.json").read_text())["state"]


@pytest.mark.slow
def test_two_workers_give_the_same_run(tmp_path: Path) -> None:
    evolve_pipeline(_config(generations=1), RunDir(tmp_path / "one"))
    evolve_pipeline(_config(generations=1, workers=2), RunDir(tmp_path / "two"))
    assert _state(tmp_path / "one") == _state(tmp_path / "two")


def test_finish_writes_a_loadable_pipeline_and_both_figures(tmp_path: Path) -> None:
    config = replace(_config(generations=0), fitness=replace(_config().fitness,
                                                             pairing="random", pairings=1))
    with RunDir(tmp_path) as run_dir:
        outcome = evolve_pipeline(config, run_dir)
        assert outcome.best is not None
        policy = finish_pipeline(config, run_dir, outcome.best, outcome.rows, "test")
    assert outcome.rows[0]["pairs"] == 4
    simple = load(tmp_path / "simplified.policy.json")
    assert simple.metrics["complexity_M"] <= policy.metrics["complexity_M"]
    for name in ("fitness.png", "evaluations.png", "config.toml", "log.csv"):
        assert (tmp_path / name).stat().st_size > 0
    again = load(tmp_path / "best.policy.json")
    stage, tree = pipeline_parts(again)
    assert tree == outcome.best.tree and stage.k == 2
    assert again.metrics["test_episodes"] == 2 and policy.metrics == again.metrics


def test_random_pairing_meets_every_individual() -> None:
    config = replace(_config(), fitness=replace(_config().fitness, pairing="random", pairings=2))
    pairs = make_pairs(config, 5, 3, generator(0, "vision_pairing", 0))
    assert len(pairs) == 10
    assert {v for v, _ in pairs} == set(range(5)) and {t for _, t in pairs} == set(range(3))


def test_bad_configs_fail_with_one_line_naming_the_key(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('[task]\nkind = "vision"\nenv = "PongNoFrameskip-v4"\n[tree]\ndepth = 3\n')
    with pytest.raises(ConfigError, match=r"bad.toml: tree.depth: unknown key"):
        load_vision_config(path)
    path.write_text('[task]\nkind = "vision"\n[fitness]\npairing = "some"\n')
    with pytest.raises(ConfigError, match="fitness.pairing: must be one of"):
        load_vision_config(path)
    path.write_text('[task]\nkind = "vision"\n')
    with pytest.raises(ConfigError, match="--workers"):
        load_vision_config(path, {"workers": 0})
