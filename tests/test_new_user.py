"""What a new user meets first (issue: the first five minutes), each through the real CLI."""

from __future__ import annotations

import subprocess
import sys
import threading
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.config import load
from dtcc.ir.program import Features
from dtcc.kinds.episodic import COMPILING, _warm_up
from dtcc.run import Reporter
from dtcc.tasks import get_task
from tests.runs import final_state, tiny_cartpole


class _Notes(Reporter):
    def __init__(self) -> None:
        self.notes: list[str] = []
        self.said = threading.Event()

    def note(self, text: str) -> None:
        self.notes.append(text)
        self.said.set()


def test_a_slow_kernel_load_is_announced(tmp_path: Path) -> None:
    config = load(tiny_cartpole(tmp_path / "c.toml", tmp_path / "run"))
    task, features = get_task("CartPole-v1"), Features("identity")
    quick, slow = _Notes(), _Notes()
    _warm_up(config, task, features, quick, after=60.0)
    assert quick.notes == []  # loaded from the cache well within the minute
    _warm_up(config, task, features, slow, after=0.0)
    slow.said.wait(5)
    assert slow.notes == [COMPILING] and "compiling the native kernels" in COMPILING


def test_resume_needs_only_the_run_directory(tmp_path: Path) -> None:
    tiny_cartpole(tmp_path / "c.toml", tmp_path / "run", n_p=8, generations=1)
    tiny_cartpole(tmp_path / "r.toml", tmp_path / "ref", n_p=8, generations=3)
    assert main(["evolve", str(tmp_path / "c.toml"), "--quiet"]) == 0
    assert main(["evolve", "--resume", "--out", str(tmp_path / "run"), "--generations", "3",
                 "--quiet"]) == 0
    assert main(["evolve", str(tmp_path / "r.toml"), "--quiet"]) == 0
    assert final_state(tmp_path / "run") == final_state(tmp_path / "ref")


def test_resume_of_a_directory_without_a_run_is_one_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["evolve", "--resume", "--out", str(tmp_path / "none"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "holds no config.toml" in err and "\n" not in err


def test_help_keeps_the_toml_tables_it_names() -> None:
    done = subprocess.run([sys.executable, "-m", "dtcc.cli", "evolve", "--help"],
                          capture_output=True, text=True, timeout=60,
                          env={"COLUMNS": "200", "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0, done.stderr
    text = " ".join(done.stdout.split())
    assert "(default: [run] scheduler)" in text and "[task] kind" in text


def test_grammar_list_names_the_lunarlander_versions_gymnasium_runs(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["grammar", "list"]) == 0
    lines = [line for line in capsys.readouterr().out.splitlines() if "lunarlander" in line]
    assert len(lines) == 2 and all("-v3" in line for line in lines)


def _iris_policy(tmp_path: Path) -> Path:
    config = Path(__file__).resolve().parents[1] / "examples" / "tabular_iris.toml"
    out = tmp_path / "iris"
    assert main(["evolve", str(config), "--generations", "2", "--out", str(out),
                 "--quiet"]) == 0
    return out / "best.policy.json"


def test_inspect_words_a_tabular_tree_in_raw_units_and_class_names(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from dtcc.policy import load

    path = _iris_policy(tmp_path)
    capsys.readouterr()
    assert main(["inspect", str(path)]) == 0
    shown = capsys.readouterr().out
    program = load(path).program
    assert program.features.kind == "minmax"
    assert "action(" not in shown and "x[" not in shown
    assert any(name in shown for name in program.outputs.names)
    assert "(cm)" in shown  # the inputs' labels, with their units


def test_tabular_progress_shows_the_chosen_trees_scores(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    config = Path(__file__).resolve().parents[1] / "examples" / "tabular_iris.toml"
    assert main(["evolve", str(config), "--generations", "1", "--out",
                 str(tmp_path / "run")]) == 0
    lines = [line for line in capsys.readouterr().err.splitlines()
             if line.startswith("gen ")]
    assert lines and all("best by accuracy:" in line for line in lines)
    assert not any(" M 0 " in f"{line} " for line in lines)  # a lone leaf is not the choice


def test_slow_evaluations_are_shown_as_seconds_each() -> None:
    from dtcc.run.progress import speed

    assert speed(12.3) == "12.3 eval/s"
    assert speed(0.05) == "20 s/eval"


def test_regions_refuse_one_input_named_twice(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    policy = Path(__file__).resolve().parent / "data" / "quick_cartpole.policy.json"
    assert main(["test", str(policy), "--regions", "--inputs", "theta,theta",
                 "--plot", str(tmp_path / "r.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert "--inputs" in err and "twice" in err and "\n" not in err
    assert not (tmp_path / "r.png").exists()
