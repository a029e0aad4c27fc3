"""Checkpoints written before the run framework (format /1) still resume, exactly."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.kinds.episodic import LOG_COLUMNS
from tests.kinds.tabular.test_run import _tabular_toml
from tests.runs import checkpoint_log, final_state, tiny_cartpole


def _as_version_1(checkpoint: Path) -> None:
    """Rewrite a checkpoint as dtcc 0.1 wrote it (discrete and co-evolution runs)."""
    data = json.loads(checkpoint.read_text())
    old = {"format": "dtcc.checkpoint/1", "config": data["config"], **data["state"],
           "log": [[row[c] for c in LOG_COLUMNS] for row in checkpoint_log(checkpoint)]}
    checkpoint.write_text(json.dumps(old))


def _as_tabular_version_1(checkpoint: Path) -> None:
    data = json.loads(checkpoint.read_text())
    checkpoint.write_text(json.dumps({"format": "dtcc.tabular.checkpoint/1",
                                      "config": data["config"],
                                      "search": data["state"]["search"],
                                      "log": checkpoint_log(checkpoint)}))


def _gym(tmp_path: Path, out: str, generations: int) -> Path:
    return tiny_cartpole(tmp_path / f"{out}.toml", tmp_path / out, n_p=6,
                         generations=generations)


@pytest.mark.e2e
def test_a_version_1_discrete_checkpoint_resumes_exactly(tmp_path: Path) -> None:
    assert main(["evolve", str(_gym(tmp_path, "whole", 3)), "--quiet"]) == 0
    assert main(["evolve", str(_gym(tmp_path, "part", 1)), "--quiet"]) == 0
    _as_version_1(tmp_path / "part" / "checkpoint.json")
    assert main(["evolve", str(_gym(tmp_path, "part", 3)), "--resume", "--quiet"]) == 0
    assert final_state(tmp_path / "whole") == final_state(tmp_path / "part")


@pytest.mark.e2e
def test_a_version_1_tabular_checkpoint_resumes_exactly(tmp_path: Path) -> None:
    assert main(["evolve", str(_tabular_toml(tmp_path, 20, 3, "whole")), "--quiet"]) == 0
    assert main(["evolve", str(_tabular_toml(tmp_path, 20, 1, "part")), "--quiet"]) == 0
    _as_tabular_version_1(tmp_path / "part" / "checkpoint.json")
    assert main(["evolve", str(_tabular_toml(tmp_path, 20, 3, "part")), "--resume",
                 "--quiet"]) == 0
    assert final_state(tmp_path / "whole") == final_state(tmp_path / "part")


def test_an_unknown_checkpoint_format_is_one_clear_error(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    assert main(["evolve", str(_gym(tmp_path, "run", 0)), "--quiet"]) == 0
    (tmp_path / "run" / "checkpoint.json").write_text('{"format": "dtcc.checkpoint/0"}')
    capsys.readouterr()
    assert main(["evolve", str(_gym(tmp_path, "run", 1)), "--resume", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "dtcc.checkpoint/0" in err[0]
