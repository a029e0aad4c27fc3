"""``dtcc evolve`` / ``test`` / ``compile`` on a vision config and its pipeline."""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.kinds.vision.config import load_vision_config

ROOT = Path(__file__).resolve().parents[3]
CONFIG = """
[task]
kind = "vision"
env = "BowlingNoFrameskip-v4"
max_steps = 40
[vision]
population = 3
[tree]
population = 3
tournament = 2
[fitness]
episodes = 1
pairing = "random"
pairings = 1
[clustering]
vision_samples = 5
tree_samples = 10
record_steps = 30
[test]
episodes = 1
max_steps = 40
[run]
generations = 0
out = "{out}"
"""


def _dtcc(*args: str) -> subprocess.CompletedProcess[str]:
    """The CLI in this process (a subprocess pays seconds of imports per command here)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(list(args))
    return subprocess.CompletedProcess(list(args), status, out.getvalue(), err.getvalue())


@pytest.mark.e2e
def test_evolve_test_baseline_and_compile_a_pipeline(tmp_path: Path) -> None:
    config = tmp_path / "tiny.toml"
    config.write_text(CONFIG.format(out=tmp_path / "run"))
    done = _dtcc("evolve", str(config), "--quiet")
    assert done.returncode == 0, done.stderr
    run = tmp_path / "run"
    for name in ("best.policy.json", "fitness.png", "evaluations.png", "log.csv",
                 "checkpoint.json", "config.toml"):
        assert (run / name).exists(), name
    policy = str(run / "best.policy.json")
    keys = {"mean", "std", "min", "max", "episodes"}
    tested = _dtcc("test", policy, "--json", "--episodes", "2", "--max-steps", "30")
    assert tested.returncode == 0, tested.stderr
    result = json.loads(tested.stdout)
    assert keys <= result.keys() and result["episodes"] == 2
    random = _dtcc("test", policy, "--json", "--episodes", "2", "--max-steps", "30",
                   "--baseline", "random")
    assert random.returncode == 0 and keys <= json.loads(random.stdout).keys()
    for target, files in (("python", ["policy.py"]), ("c", ["policy.c", "policy.h"])):
        done = _dtcc("compile", policy, "--target", target, "--out-dir", str(tmp_path / "out"))
        assert done.returncode == 0, done.stderr
        assert all((tmp_path / "out" / f).exists() for f in files)
    bad = _dtcc("test", policy, "--baseline", "greedy")
    assert bad.returncode == 2 and bad.stderr.strip().count("\n") == 0
    assert "dtcc: error: --baseline: must be 'random'" in bad.stderr


def test_a_bad_vision_config_fails_with_one_line(tmp_path: Path) -> None:
    config = tmp_path / "bad.toml"
    config.write_text('[task]\nkind = "vision"\nenv = "Pong-v5"\n')
    done = _dtcc("evolve", str(config))
    assert done.returncode == 2 and done.stderr.strip().count("\n") == 0, done.stderr
    assert "task.env: unknown Atari task 'Pong-v5'" in done.stderr
    config.write_text('[task]\nkind = "vision"\n')
    done = _dtcc("evolve", str(config), "--env", "CartPole-v1")
    assert done.returncode == 2 and "not apply to vision configs" in done.stderr


@pytest.mark.parametrize("name", ["pong", "bowling", "boxing"])
def test_the_example_configs_load_at_table_5_1_and_quick_scale(name: str) -> None:
    full = load_vision_config(ROOT / "examples" / f"{name}.toml")
    assert (full.vision.population, full.tree.population, full.run.generations) == (50, 50, 100)
    assert (full.tree.max_depth, full.tree.condition_depth, full.tree.tournament) == (4, 2, 10)
    assert (full.fitness.episodes, full.fitness.pairing, full.vision.sigma) == (3, "all", 0.1)
    quick = load_vision_config(ROOT / "examples" / "quick" / f"{name}.toml")
    # Quick configs fit the 2 cores a laptop or CI machine has (Boxing uses both).
    assert 1 <= quick.run.workers <= 2 and quick.task.env == full.task.env
