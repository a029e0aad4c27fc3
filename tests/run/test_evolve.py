"""The evolve loop on the real CartPole-v1: determinism, workers, resume after SIGKILL."""

import json
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.config import load
from tests.runs import (
    LONG_RUN,
    checkpoint_log,
    final_state,
    interrupt_after_first_checkpoint,
    killed_and_resumed,
    resume_extends_exactly,
)

TINY = """
[task]
env = "CartPole-v1"
[grammar]
path = "cartpole_orthogonal.bnf"
[ge]
n_p = {n_p}
genotype_length = 200
p_c = 0.1
[fitness]
episodes = 3
[test]
episodes = 5
[run]
seed = 7
generations = {generations}
out = "{out}"
"""


def _config(tmp_path: Path, n_p: int = 8, generations: int = 3, out: str = "run") -> Path:
    path = tmp_path / f"{out}.toml"
    path.write_text(TINY.format(n_p=n_p, generations=generations, out=tmp_path / out))
    return path


@pytest.mark.e2e
def test_one_and_two_workers_give_the_same_run(tmp_path: Path) -> None:
    for workers in (1, 2):
        assert main(["evolve", str(_config(tmp_path, out=f"w{workers}")), "--workers",
                     str(workers), "--quiet"]) == 0
    assert final_state(tmp_path / "w1") == final_state(tmp_path / "w2")
    p1 = json.loads((tmp_path / "w1" / "best.policy.json").read_text())
    p2 = json.loads((tmp_path / "w2" / "best.policy.json").read_text())
    assert p1["metrics"] == p2["metrics"] and p1["tree"] == p2["tree"]


@pytest.mark.e2e
def test_run_directory_contents(tmp_path: Path) -> None:
    assert main(["evolve", str(_config(tmp_path)), "--quiet"]) == 0
    run = tmp_path / "run"
    assert {p.name for p in run.iterdir()} >= {"config.toml", "log.csv", "checkpoint.json",
                                              "best.policy.json", "fitness.png"}
    lines = (run / "log.csv").read_text().splitlines()
    assert lines[0] == "generation,best,mean,median,valid_share,evaluations,env_steps,seconds"
    assert len(lines) == 1 + 4  # generation 0 (initial population) + 3
    assert (run / "fitness.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    policy = json.loads((run / "best.policy.json").read_text())
    assert policy["format"] == "dtcc.policy/1"
    assert policy["metrics"]["test_episodes"] == 5
    assert all(leaf["action"] in (0, 1) for leaf in policy["leaves"].values())
    # the resolved config.toml reproduces the run's configuration
    assert load(run / "config.toml").ge == load(_config(tmp_path)).ge


@pytest.mark.e2e
def test_resume_extends_a_finished_run_exactly(tmp_path: Path) -> None:
    assert resume_extends_exactly(_config, tmp_path)


@pytest.mark.e2e
def test_sigkill_then_resume_ends_identical(tmp_path: Path) -> None:
    ref, res = killed_and_resumed(_config, tmp_path)
    assert ref["metrics"] == res["metrics"]


@pytest.mark.e2e
def test_ctrl_c_finishes_the_generation_and_exits_cleanly(tmp_path: Path) -> None:
    config = _config(tmp_path, n_p=16, generations=LONG_RUN, out="int")
    checkpoint = tmp_path / "int" / "checkpoint.json"
    status, err = interrupt_after_first_checkpoint(config, checkpoint)
    assert status == 130, err
    assert "--resume" in err and "Traceback" not in err
    log = checkpoint_log(checkpoint)
    assert 1 <= len(log) < LONG_RUN + 1
    assert main(["evolve", str(config), "--resume", "--generations", str(len(log)),
                 "--quiet"]) == 0
    assert (tmp_path / "int" / "best.policy.json").exists()
