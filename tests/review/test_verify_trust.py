"""What makes a ``verify`` answer trustworthy: the same under any hash seed, bounded in
time, and a counterexample only where the interpreter, the emitted Python and C agree.

The commands run the real CLI in fresh interpreters: ``PYTHONHASHSEED`` only takes effect
at start-up, and the LP's remembered answers must not carry over between runs.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from dtcc.ir.parse import parse
from dtcc.ir.program import Outputs, Program
from dtcc.ir.walk import leaves
from dtcc.policy import LeafStats, Policy
from dtcc.review.confirm import Disagreement, agreed, answers
from dtcc.tasks import get_task

CARTPOLE = Path(__file__).parents[1] / "data" / "quick_cartpole.policy.json"
SEEDS = ("0", "12", "4242")
# Queries whose counterexample moved with the hash seed before issue 28 (MountainCar-v0).
QUERIES = [
    ("action(2)", ["position < -1.0", "(velocity + (0.75 * position)) < ((0.35 * velocity)"
                   " - 0.26)"], "action == 0"),
    ("if velocity > -0.37 then action(1) else action(0)",
     ["(0.0469 * velocity + -0.963 * position) > 0.8091", "position <= -1.1158",
      "(-0.9045 * velocity + 0.767 * position) < 0.7"], "action == 2"),
]


def _policy(text: str) -> Policy:
    task = get_task("MountainCar-v0")
    tree = parse(text, task.signature)
    program = Program(task.inputs, tree, Outputs("discrete", task.actions), task_id=task.id)
    return Policy(program, {leaf.id: LeafStats(action=leaf.output.k)  # type: ignore[union-attr]
                            for leaf in leaves(tree)})


def _dtcc(*args: str, seed: str = "0") -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONHASHSEED": seed}
    return subprocess.run([sys.executable, "-m", "dtcc.cli", *args], capture_output=True,
                          text=True, timeout=300, env=env)


@pytest.mark.e2e
@pytest.mark.c_lang
@pytest.mark.parametrize("number", range(len(QUERIES)))
def test_verify_json_is_byte_identical_under_any_hash_seed(tmp_path: Path,
                                                           number: int) -> None:
    text, assume, expect = QUERIES[number]
    path = _policy(text).save(tmp_path / "p.policy.json")
    args = ["verify", str(path), "--json", "--expect", expect]
    for condition in assume:
        args += ["--assume", condition]
    runs = [_dtcc(*args, seed=seed) for seed in SEEDS]
    assert all(run.returncode == 1 for run in runs), [run.stderr for run in runs]
    assert len({run.stdout for run in runs}) == 1, [run.stdout for run in runs]
    found = json.loads(runs[0].stdout)
    assert found["verdict"] == "fails" and found["counterexample"] is not None


ASSUME = ["theta + 0.5 * omega > 0.3", "theta > -0.01", "omega > -0.3", "omega < 5"]


@pytest.mark.e2e
def test_a_path_over_the_time_limit_is_unknown_and_said_so() -> None:
    args = ["verify", str(CARTPOLE), "--expect", "action == push_right"]
    for condition in ASSUME:
        args += ["--assume", condition]
    proven = _dtcc(*args, "--json")
    assert proven.returncode == 0 and json.loads(proven.stdout)["verdict"] == "holds"
    late = _dtcc(*args, "--json", "--timeout", "0", "--search", "100")
    assert late.returncode == 3, late.stderr
    found = json.loads(late.stdout)
    assert found["verdict"] == "unknown" and found["timeout"] == 0
    assert found["timed_out"] >= 1 and found["undecided"] >= found["timed_out"]
    said = _dtcc(*args, "--timeout", "0", "--search", "100")
    assert said.returncode == 3 and "over the --timeout of 0 s" in said.stdout
    assert _dtcc(*args, "--timeout", "-1").returncode == 2


def test_a_disagreement_is_refused_with_all_three_answers() -> None:
    obs = (0.5, -0.25)
    with pytest.raises(Disagreement) as error:
        agreed({"interpreter": "0", "python": "0", "c": "1"}, obs)
    message = str(error.value)
    assert "interpreter 0" in message and "python 0" in message and "c 1" in message
    assert "0x1.0000000000000p-1" in message  # the observation, exactly
    with pytest.raises(Disagreement):
        agreed({"interpreter": "2", "python": "1", "c": None}, obs)
    assert agreed({"interpreter": "2", "python": "2", "c": None}, obs)["c"] is None


@pytest.mark.c_lang
def test_real_answers_of_two_programs_are_refused_and_one_programs_pass() -> None:
    # Real runs (interpreter, python -I -S, gcc): one policy's C against another's answers.
    left = _policy("if position < 0 then action(0) else action(2)")
    right = _policy("if position < 0 then action(1) else action(2)")
    obs = (-0.5, 0.0)
    mine, theirs = answers(left, obs), answers(right, obs)
    assert agreed(mine, obs) == {"interpreter": "0", "python": "0", "c": "0"}
    with pytest.raises(Disagreement, match="interpreter 0, python 0, c 1"):
        agreed({**mine, "c": theirs["c"]}, obs)
