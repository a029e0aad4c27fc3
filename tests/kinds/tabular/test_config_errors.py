"""Bad values in a tabular config or on its command line: one line, exit 2 (issue 10)."""

import subprocess
import sys
from pathlib import Path

import pytest

from tests.kinds.tabular.test_run import _tabular_toml


def _one_line(result: subprocess.CompletedProcess[str], *fragments: str) -> None:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dtcc: error: "), result.stderr
    assert all(f in lines[0] for f in fragments), lines[0]


def _evolve(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "dtcc.cli", "evolve", *args, "--quiet"],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.e2e
@pytest.mark.parametrize(("option", "value", "key"), [
    ("--seed", "-1", "--seed"), ("--workers", "0", "--workers")])
def test_bad_command_line_values(tmp_path: Path, option: str, value: str, key: str) -> None:
    config = _tabular_toml(tmp_path, 10, 1)
    _one_line(_evolve(str(config), option, value), key)
    assert not (tmp_path / "run").exists()


@pytest.mark.e2e
@pytest.mark.parametrize(("old", "new", "key"), [
    ("seed = 0", "seed = -1", "run.seed"), ("workers = 1", "workers = 0", "run.workers"),
    ("p_c = 0.05", "p_c = 1.5", "search.p_c"), ("max_wraps = 0", "max_wraps = -1", "max_wraps")])
def test_bad_values_in_the_file_name_the_file_and_key(tmp_path: Path, old: str, new: str,
                                                      key: str) -> None:
    config = _tabular_toml(tmp_path, 10, 1)
    text = config.read_text()
    assert old in text
    config.write_text(text.replace(old, new))
    _one_line(_evolve(str(config)), key, str(config))
