"""Co-evolution on the real MountainCarContinuous-v0: determinism, workers, resume, outputs."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from dtcc.cli import main
from dtcc.config import load
from dtcc.kinds.registry import evolve
from dtcc.policy import load as load_policy
from dtcc.rl import episode_seeds
from dtcc.rl.scoring import TEST_SPAWN_KEY, test_policy
from dtcc.run import RunDir
from dtcc.tasks import get_task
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
env = "MountainCarContinuous-v0"
[grammar]
path = "mountaincar_continuous.bnf"
[ge]
n_p = {n_p}
genotype_length = 100
p_c = 0.05
tournament = 3
[qlearning]
epsilon = 0.05
learning_rate = 0.001
[fitness]
episodes = 2
[coevo]
n_actions = 4
population = 6
selection = 2
n_pairs = {n_p}
[test]
episodes = 3
[run]
seed = 5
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
    one, two = final_state(tmp_path / "w1"), final_state(tmp_path / "w2")
    assert one == two
    assert len(one["umda"]["history"]) == 4 and len(one["best"]["actions"]) == 4
    p1 = json.loads((tmp_path / "w1" / "best.policy.json").read_text())
    p2 = json.loads((tmp_path / "w2" / "best.policy.json").read_text())
    assert p1["metrics"] == p2["metrics"] and p1["task"] == p2["task"]


@pytest.mark.e2e
def test_run_directory_holds_a_continuous_policy_in_every_target(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["evolve", str(_config(tmp_path)), "--quiet"]) == 0
    run = tmp_path / "run"
    assert {p.name for p in run.iterdir()} >= {
        "config.toml", "log.csv", "checkpoint.json", "best.policy.json", "fitness.png",
        "actions.png", "simplified.policy.json", "policy.py", "policy.h", "policy.c",
        "policy.md"}
    assert (run / "actions.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    policy = json.loads((run / "best.policy.json").read_text())
    outputs = policy["task"]["outputs"]
    assert outputs["kind"] == "continuous" and outputs["names"] == ["force"]
    assert len(outputs["table"]) == 4 and all(-1 <= row[0] <= 1 for row in outputs["table"])
    best = json.loads((run / "checkpoint.json").read_text())["state"]["best"]
    assert outputs["table"] == best["actions"]
    assert all(0 <= leaf["action"] < 4 and len(leaf["q"]) == 4
               for leaf in policy["leaves"].values())
    assert "[coevo]" in (run / "config.toml").read_text()
    assert load(run / "config.toml").coevo == load(_config(tmp_path)).coevo
    assert "-> tuple[float, ...]" in (run / "policy.py").read_text()
    _emitted_python_scores_like_the_test(run)
    capsys.readouterr()
    assert main(["test", str(run / "simplified.policy.json"), "--episodes", "3",
                 "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["episodes"] == 3 and summary["threshold"] == 90
    assert summary["mean"] == pytest.approx(policy["metrics"]["test_mean"])


def _emitted_python_scores_like_the_test(run: Path) -> None:
    """The compiled policy.py, driving gymnasium itself, earns the simplified policy's test
    returns exactly (same test episode seeds)."""
    spec = importlib.util.spec_from_file_location("emitted_policy", run / "policy.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    policy = load_policy(run / "simplified.policy.json")
    task = get_task(policy.program.task_id)
    expected = test_policy(policy, task, 3, 5)
    seeds = episode_seeds(np.random.SeedSequence(5, spawn_key=TEST_SPAWN_KEY), 3, "test")
    env = task.make()
    returns = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(np.array(module.act(obs.tolist())))
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
    env.close()
    assert tuple(returns) == expected.returns


@pytest.mark.e2e
def test_resume_extends_a_finished_run_exactly(tmp_path: Path) -> None:
    assert resume_extends_exactly(_config, tmp_path)


@pytest.mark.e2e
def test_sigkill_then_resume_ends_identical(tmp_path: Path) -> None:
    ref, res = killed_and_resumed(_config, tmp_path)
    assert ref["metrics"] == res["metrics"] and ref["task"] == res["task"]


@pytest.mark.e2e
def test_ctrl_c_finishes_the_generation_and_exits_cleanly(tmp_path: Path) -> None:
    config = _config(tmp_path, n_p=16, generations=LONG_RUN, out="int")
    checkpoint = tmp_path / "int" / "checkpoint.json"
    status, err = interrupt_after_first_checkpoint(config, checkpoint)
    assert status == 130, err
    assert "--resume" in err and "Traceback" not in err
    data, log = json.loads(checkpoint.read_text()), checkpoint_log(checkpoint)
    assert 1 <= len(log) < LONG_RUN + 1
    assert len(data["state"]["umda"]["history"]) == len(log)
    assert main(["evolve", str(config), "--resume", "--generations", str(len(log)),
                 "--quiet"]) == 0
    assert (tmp_path / "int" / "actions.png").exists()


def test_a_discrete_checkpoint_cannot_resume_as_co_evolution(tmp_path: Path) -> None:
    config = load(_config(tmp_path, generations=0))
    evolve(config, RunDir(config.run.out))
    path = tmp_path / "run" / "checkpoint.json"
    data = json.loads(path.read_text())
    del data["state"]["umda"]
    path.write_text(json.dumps(data))
    assert main(["evolve", str(_config(tmp_path, generations=1)), "--resume", "--quiet"]) == 2


def test_a_coevo_table_on_a_discrete_task_is_refused(tmp_path: Path) -> None:
    path = _config(tmp_path)
    path.write_text(path.read_text().replace("MountainCarContinuous-v0", "MountainCar-v0")
                    .replace("mountaincar_continuous.bnf", "mountaincar_orthogonal.bnf"))
    assert main(["evolve", str(path), "--quiet"]) == 2
    assert not (tmp_path / "run" / "checkpoint.json").exists()
