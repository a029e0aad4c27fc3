"""One typo does not take the machine down (issue 25, items 13 and 14).

A size the user gives is checked against what it would allocate or start, and refused in
one line naming the limit before any work; a run with worker processes says so before the
pool starts. Through the real CLI, in a fresh interpreter.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dtcc.config import MAX_WORKERS_PER_CORE
from tests.runs import tiny_cartpole


def _dtcc(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "dtcc.cli", *args], capture_output=True,
                          text=True, timeout=timeout)


def _one_line(done: subprocess.CompletedProcess[str], *fragments: str) -> str:
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dtcc: error: "), done.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def _cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def test_workers_above_the_cap_are_one_line_quickly(tmp_path: Path) -> None:
    limit = MAX_WORKERS_PER_CORE * _cores()
    config = tiny_cartpole(tmp_path / "c.toml", tmp_path / "run", workers=10_000)
    start = time.monotonic()
    line = _one_line(_dtcc("evolve", str(config)), "run.workers", str(limit))
    assert "10000" in line
    line = _one_line(_dtcc("evolve", str(tiny_cartpole(tmp_path / "d.toml", tmp_path / "r2")),
                           "--workers", str(limit + 1)), str(limit))
    assert time.monotonic() - start < 60
    assert not (tmp_path / "run").exists() and not (tmp_path / "r2").exists()


def test_a_run_with_workers_says_so_before_the_pool_starts(tmp_path: Path) -> None:
    config = tiny_cartpole(tmp_path / "c.toml", tmp_path / "run", workers=2, generations=0)
    done = _dtcc("evolve", str(config), timeout=300)
    assert done.returncode == 0, done.stderr
    lines = done.stderr.splitlines()
    starting = [i for i, line in enumerate(lines) if "starting 2 worker processes" in line]
    generation = [i for i, line in enumerate(lines) if line.lstrip().startswith("gen ")]
    assert starting and (not generation or starting[0] < generation[0]), done.stderr


@pytest.mark.parametrize(("n_p", "length"), [(4, 99_999_999_999_999), (100_000_000, 1000)])
def test_a_huge_population_is_one_line(tmp_path: Path, n_p: int, length: int) -> None:
    config = tiny_cartpole(tmp_path / "c.toml", tmp_path / "run")
    config.write_text(config.read_text().replace("n_p = 4\n", f"n_p = {n_p}\n")
                      .replace("genotype_length = 100\n", f"genotype_length = {length}\n"))
    _one_line(_dtcc("evolve", str(config)), "ge.", "codons", "limit")


def test_a_huge_tabular_population_is_one_line(tmp_path: Path) -> None:
    data = Path(__file__).resolve().parents[2] / "examples" / "data" / "iris.csv"
    config = tmp_path / "t.toml"
    config.write_text(f'[task]\nkind = "tabular"\ndata = "{data}"\ntarget = "target"\n'
                      '[search]\nn_p = 10\ngenotype_length = 99999999999999\n'
                      f'[run]\ngenerations = 1\nout = "{tmp_path / "run"}"\n')
    _one_line(_dtcc("evolve", str(config)), "search.genotype_length", "limit")


def test_team_max_cycles_are_bounded(tmp_path: Path) -> None:
    """Item 13: ``--max-cycles 100000000`` once allocated (max_cycles + 1, 12) up front."""
    from dtcc.tasks.battlefield import MAX_CYCLES

    team = tmp_path / "t.team.json"
    team.write_text('{"format": "dtcc.team/1"}')
    _one_line(_dtcc("test", str(team), "--max-cycles", "100000000"), "--max-cycles",
              str(MAX_CYCLES))
    for key in ("[task]\nkind = \"team\"\nmax_cycles = 100000000\n",
                "[task]\nkind = \"team\"\n[test]\nmax_cycles = 100000000\n"):
        config = tmp_path / "team.toml"
        config.write_text(key + f'[run]\nout = "{tmp_path / "run"}"\n')
        _one_line(_dtcc("evolve", str(config)), "max_cycles", str(MAX_CYCLES))
