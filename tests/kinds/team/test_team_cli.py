"""The team file and ``dtcc test``/``simplify`` on it, through the real CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.errors import PolicyError
from dtcc.kinds.team.team import load_team, loads_team
from dtcc.kinds.team.testing import KEYS


def _dtcc(*args: str) -> subprocess.CompletedProcess[str]:
    """The real command in a subprocess, as a user runs it."""
    return subprocess.run([sys.executable, "-m", "dtcc.cli", *args], capture_output=True,
                          text=True, timeout=300)


def _here(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    """The same command in this process (no interpreter start-up: magent2 imports slowly)."""
    status = main(list(args))
    out = capsys.readouterr()
    return status, out.out, out.err


def test_team_file_round_trips(team_file: Path) -> None:
    team = load_team(team_file)
    assert [a.name for a in team.agents] == [f"blue_{i}" for i in range(12)]
    assert set(KEYS) <= set(team.metrics)
    again = loads_team(json.dumps(team.to_json()))
    assert again.agents == team.agents
    covered = [sum(s.coverage or 0 for s in a.leaves.values()) for a in team.agents]
    assert all(abs(c - 1.0) < 1e-9 or c == 0 for c in covered)


@pytest.mark.parametrize("edit, where", [
    (lambda d: d.update(format="dtcc.team/9"), "format"),
    (lambda d: d["agents"].pop(), "agents"),
    (lambda d: d["agents"][0]["leaves"].update({"99": {"action": 1}}), "agents[0].leaves"),
    (lambda d: d["task"].update(id="nowhere"), "task.id"),
    (lambda d: d["agents"][3]["tree"].update(kind="bogus"), "agents[3].tree"),
])
def test_bad_team_files_fail_with_one_line(team_file: Path, tmp_path: Path, edit, where) -> None:
    doc = json.loads(team_file.read_text())
    edit(doc)
    bad = tmp_path / "bad.team.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(PolicyError, match=where.replace("[", r"\[").replace("]", r"\]")):
        load_team(bad)


def test_the_cli_reports_a_bad_team_file_in_one_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.team.json"
    bad.write_text('{"format": "dtcc.team/1", "task": 3, "agents": []}')
    result = _dtcc("test", str(bad), "--episodes", "1")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("dtcc: error:")
    assert "task" in result.stderr


def test_dtcc_test_json_and_random_baseline(team_file: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    args = ("test", str(team_file), "--episodes", "2", "--max-cycles", "10", "--json")
    team = json.loads(_here(capsys, *args)[1])
    random = json.loads(_here(capsys, *args, "--baseline", "random")[1])
    common = ("mean", "std", "episodes", "seed")
    assert sorted(team) == sorted(random) == sorted({*KEYS, *common})
    assert team["mean"] == team["return_mean"] and team["seed"] == 0
    assert team["episodes"] == random["episodes"] == 2
    table = _here(capsys, "test", str(team_file), "--episodes", "1", "--max-cycles", "10")[1]
    assert "team kills" in table and "agents' returns" in table


def test_simplify_works_per_agent(team_file: Path, tmp_path: Path,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "simple.team.json"
    status, stdout, stderr = _here(capsys, "simplify", str(team_file), "-o", str(out),
                                   "--episodes", "2")
    assert status == 0, stderr
    assert sum(line.startswith("blue_") for line in stdout.splitlines()) == 12
    assert len(load_team(out).agents) == 12


def test_bad_team_configs_fail_with_one_line(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    config = tmp_path / "bad.toml"
    config.write_text('[task]\nkind = "team"\n\n[team]\nmode = "solo"\n')
    status, _, err = _here(capsys, "evolve", str(config), "--out", str(tmp_path / "run"))
    assert status == 2
    assert err.count("\n") == 1 and "team.mode" in err
    config.write_text('[task]\nkind = "team"\nenv = "nowhere"\n')
    status, _, err = _here(capsys, "evolve", str(config), "--out", str(tmp_path / "run"))
    assert status == 2 and err.count("\n") == 1 and "task.env" in err
