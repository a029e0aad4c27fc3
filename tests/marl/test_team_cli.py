"""The team file and ``dtcc test``/``simplify`` on it, through the real CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from dtcc.errors import PolicyError
from dtcc.marl.team import load_team, loads_team
from dtcc.marl.testing import KEYS


def _dtcc(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "dtcc.cli", *args], capture_output=True,
                          text=True, timeout=300)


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
    bad.write_text('{"format": "dtcc.team/1", "task": 3}')
    result = _dtcc("test", str(bad), "--episodes", "1")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("dtcc: error:")
    assert "task" in result.stderr


def test_dtcc_test_json_and_random_baseline(team_file: Path) -> None:
    args = ("test", str(team_file), "--episodes", "2", "--max-cycles", "10", "--json")
    team = json.loads(_dtcc(*args).stdout)
    random = json.loads(_dtcc(*args, "--baseline", "random").stdout)
    assert sorted(team) == sorted(random) == sorted(KEYS)
    assert team["episodes"] == random["episodes"] == 2
    table = _dtcc("test", str(team_file), "--episodes", "1", "--max-cycles", "10").stdout
    assert "team kills" in table and "agents' returns" in table


def test_simplify_works_per_agent(team_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "simple.team.json"
    result = _dtcc("simplify", str(team_file), "-o", str(out), "--episodes", "2")
    assert result.returncode == 0, result.stderr
    assert sum(line.startswith("blue_") for line in result.stdout.splitlines()) == 12
    assert len(load_team(out).agents) == 12
