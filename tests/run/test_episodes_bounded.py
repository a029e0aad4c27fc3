"""A number of episodes is checked against what it keeps (issue 25, item 13).

Every episode's seed and figures are held until the end, so ``--episodes 1000000000000``
asked numpy for 7.3 TiB (an ArrayMemoryError traceback) and a config key did the same in
a run. Now every way of giving it, options and config keys, is one line naming the limit,
before any episode. Through the real CLI, in a fresh interpreter.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from dtcc.validate import MAX_EPISODES
from tests.run.test_bounded import _dtcc, _one_line
from tests.runs import tiny_cartpole

_POLICY = Path(__file__).resolve().parents[1] / "data" / "quick_cartpole.policy.json"
_HUGE = "1000000000000"


@pytest.mark.parametrize("command", ["test", "simplify"])
def test_huge_episodes_option_is_one_line_quickly(command: str, tmp_path: Path) -> None:
    extra = ["-o", str(tmp_path / "s.policy.json")] if command == "simplify" else []
    start = time.monotonic()
    line = _one_line(_dtcc(command, str(_POLICY), "--episodes", _HUGE, *extra), "--episodes",
                     str(MAX_EPISODES))
    assert _HUGE in line
    assert time.monotonic() - start < 60
    assert not (tmp_path / "s.policy.json").exists()


@pytest.mark.parametrize("section", ["fitness", "test"])
def test_huge_episodes_key_is_one_line(section: str, tmp_path: Path) -> None:
    config = tiny_cartpole(tmp_path / "c.toml", tmp_path / "run")
    text = config.read_text().replace(f"[{section}]\nepisodes = 2\n",
                                      f"[{section}]\nepisodes = {_HUGE}\n")
    config.write_text(text)
    _one_line(_dtcc("evolve", str(config)), f"{section}.episodes", str(MAX_EPISODES))
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("section", ["team", "test"])
def test_huge_team_episodes_key_is_one_line(section: str, tmp_path: Path) -> None:
    config = tmp_path / "team.toml"
    config.write_text(f'[task]\nkind = "team"\n[{section}]\nepisodes = {_HUGE}\n'
                      f'[run]\nout = "{tmp_path / "run"}"\n')
    _one_line(_dtcc("evolve", str(config)), f"{section}.episodes", str(MAX_EPISODES))
    assert not (tmp_path / "run").exists()
