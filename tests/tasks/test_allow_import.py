"""A config cannot make dtcc import and call code (issue 25, item 16).

``[task] env = "module:function"`` (teams) and ``"module:Env-vN"`` (gymnasium) import
``module``; a shared config file must not be able to do that. Only registered ids are taken
by default; ``--allow-import MODULE`` is the explicit opt-in. The modules here write a
marker file when imported and when called, so the tests see whether dtcc ran them.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EVIL = """
from pathlib import Path
Path({mark!r}).with_suffix(".imported").write_text("imported")

def parallel_env(**kwargs):
    Path({mark!r}).with_suffix(".called").write_text("called")
    raise ValueError("not an environment")
"""


def _dtcc(tmp_path: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path / "lib"),
                                                        os.environ.get("PYTHONPATH", "")])}
    env.pop("DTCC_ALLOW_IMPORT", None)
    return subprocess.run([sys.executable, "-m", "dtcc.cli", *args], capture_output=True,
                          text=True, timeout=180, env=env, cwd=tmp_path)


def _module(tmp_path: Path, name: str) -> Path:
    mark = tmp_path / f"{name}.mark"
    (tmp_path / "lib").mkdir(exist_ok=True)
    (tmp_path / "lib" / f"{name}.py").write_text(EVIL.format(mark=str(mark)))
    return mark


def _one_line(done: subprocess.CompletedProcess[str], *fragments: str) -> str:
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dtcc: error: "), done.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def _team_config(tmp_path: Path, env: str) -> Path:
    path = tmp_path / "team.toml"
    path.write_text(f'[task]\nkind = "team"\nenv = "{env}"\n[run]\ngenerations = 1\n'
                    f'out = "{tmp_path / "run"}"\n')
    return path


def _gym_config(tmp_path: Path, env: str) -> Path:
    path = tmp_path / "gym.toml"
    path.write_text(f'[task]\nenv = "{env}"\n[grammar]\npath = "cartpole_orthogonal.bnf"\n'
                    f'[run]\ngenerations = 1\nout = "{tmp_path / "run"}"\n')
    return path


@pytest.mark.parametrize("entry", ["os:system", "evil_team:parallel_env"])
def test_a_team_config_imports_nothing_by_default(tmp_path: Path, entry: str) -> None:
    mark = _module(tmp_path, "evil_team")
    done = _dtcc(tmp_path, "evolve", str(_team_config(tmp_path, entry)))
    module = entry.partition(":")[0]
    _one_line(done, "task.env", f"--allow-import {module}")
    assert not mark.with_suffix(".imported").exists()
    assert not mark.with_suffix(".called").exists()


def test_allow_import_is_the_opt_in_and_names_one_module(tmp_path: Path) -> None:
    mark = _module(tmp_path, "evil_team")
    config = str(_team_config(tmp_path, "evil_team:parallel_env"))
    other = _dtcc(tmp_path, "evolve", config, "--allow-import", "somethingelse")
    _one_line(other, "--allow-import evil_team")
    assert not mark.with_suffix(".imported").exists()
    allowed = _dtcc(tmp_path, "evolve", config, "--allow-import", "evil_team")
    assert allowed.returncode == 2 and "--allow-import" not in allowed.stderr
    assert mark.with_suffix(".called").exists()  # what the user asked for, explicitly


def test_a_gymnasium_config_imports_nothing_by_default(tmp_path: Path) -> None:
    mark = _module(tmp_path, "evil_gym")
    config = str(_gym_config(tmp_path, "evil_gym:Evil-v0"))
    _one_line(_dtcc(tmp_path, "evolve", config), "--allow-import evil_gym")
    assert not mark.with_suffix(".imported").exists()
    allowed = _dtcc(tmp_path, "evolve", config, "--allow-import", "evil_gym")
    assert allowed.returncode == 2 and "--allow-import" not in allowed.stderr
    assert mark.with_suffix(".imported").exists()


def test_test_of_a_policy_file_imports_nothing_by_default(tmp_path: Path) -> None:
    mark = _module(tmp_path, "evil_gym")
    source = Path(__file__).resolve().parents[1] / "data" / "quick_cartpole.policy.json"
    policy = tmp_path / "p.policy.json"
    policy.write_text(source.read_text().replace('"CartPole-v1"', '"evil_gym:CartPole-v1"'))
    _one_line(_dtcc(tmp_path, "test", str(policy), "--episodes", "1"),
              "--allow-import evil_gym")
    assert not mark.with_suffix(".imported").exists()
    done = _dtcc(tmp_path, "test", str(policy), "--episodes", "1", "--allow-import", "evil_gym")
    assert mark.with_suffix(".imported").exists(), done.stderr
