"""One behaviour for every run kind, each through the real CLI (issue: run kinds as plug-ins).

For each of the five kinds — discrete, continuous, tabular, team, vision — a tiny config
runs end to end and must: stop on Ctrl-C with exit 130, its checkpoint kept and nothing
final written, then resume to the run an uninterrupted one gives; give the same run on
``--scheduler local`` as on ``--workers 2``; refuse an unreachable scheduler in one line
before touching its directory; read ``--seed --generations --out --force --quiet`` alike
(``generations = N`` is N generations after the initial population); and answer ``dtcc test
--json`` with the common keys.
"""

from __future__ import annotations

import json
import shlex
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.kinds.continuous.test_loop import TINY as CONTINUOUS
from tests.kinds.tabular.test_run import _tabular_toml
from tests.kinds.vision.test_cli import CONFIG as VISION
from tests.runs import LONG_RUN, checkpoint_log, final_state, tiny_cartpole

pytestmark = pytest.mark.e2e

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

TEAM = """
[task]
kind = "team"
max_cycles = 12
[ge]
n_p = 4
genotype_length = 60
[team]
episodes = 2
[test]
episodes = 2
max_cycles = 12
[run]
seed = 3
generations = {generations}
out = "{out}"
"""

RUN_FILES = {".dtcc-run", "config.toml", "log.csv", "log.jsonl", "checkpoint.json",
             "grammar.bnf"}
"""What a run directory may hold before its run has finished (tabular writes its grammar)."""


@dataclass(frozen=True)
class Case:
    """One kind's tiny config and the file its run ends with."""

    name: str
    write: Callable[[Path, Path, int], Path]
    """(folder for the config, run directory, generations) -> the config's path."""
    artefact: str
    test_args: tuple[str, ...] = ()


def _discrete(folder: Path, out: Path, generations: int) -> Path:
    return tiny_cartpole(folder / f"{out.name}.toml", out, n_p=8, generations=generations)


def _continuous(folder: Path, out: Path, generations: int) -> Path:
    path = folder / f"{out.name}.toml"
    path.write_text(CONTINUOUS.format(n_p=6, generations=generations, out=out))
    return path


def _tabular(folder: Path, out: Path, generations: int) -> Path:
    path = _tabular_toml(folder, 10, generations, out.name)
    assert str(out) in path.read_text()
    return path


def _team(folder: Path, out: Path, generations: int) -> Path:
    path = folder / f"{out.name}.toml"
    path.write_text(TEAM.format(generations=generations, out=out))
    return path


def _vision(folder: Path, out: Path, generations: int) -> Path:
    path = folder / f"{out.name}.toml"
    text = VISION.format(out=out).replace("generations = 0", f"generations = {generations}")
    assert f"generations = {generations}" in text
    path.write_text(text)
    return path


CASES = [
    Case("discrete", _discrete, "best.policy.json"),
    Case("continuous", _continuous, "best.policy.json"),
    Case("tabular", _tabular, "best.policy.json",
         ("--data", str(EXAMPLES / "data" / "breast_cancer.csv"))),
    Case("team", _team, "best.team.json", ("--baseline", "random")),
    Case("vision", _vision, "best.policy.json", ("--max-steps", "30")),
]
KINDS = pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])


def _dtcc(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "dtcc.cli", *args], capture_output=True,
                          text=True, timeout=timeout)


def _state(out: Path) -> dict[str, object]:
    return final_state(out)


def _one_line(done: subprocess.CompletedProcess[str]) -> str:
    assert done.returncode == 2, (done.returncode, done.stderr)
    err = done.stderr.strip()
    assert err.startswith("dtcc: error: ") and "\n" not in err, err
    return err


def _interrupt(config: Path, checkpoint: Path) -> tuple[int, str]:
    """Start a long run, Ctrl-C it after its first checkpoint; its exit status and stderr."""
    proc = subprocess.Popen([sys.executable, "-m", "dtcc.cli", "evolve", str(config),
                             "--generations", str(LONG_RUN), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and proc.poll() is None:
        if checkpoint.exists() and checkpoint_log(checkpoint):
            break
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()[1]
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=240)
    return proc.returncode, err


@KINDS
def test_ctrl_c_keeps_the_checkpoint_writes_nothing_final_and_resumes_exactly(
        case: Case, tmp_path: Path) -> None:
    out = tmp_path / "run"
    status, err = _interrupt(case.write(tmp_path, out, 1), out / "checkpoint.json")
    assert status == 130, err
    assert {p.name for p in out.iterdir()} <= RUN_FILES, sorted(p.name for p in out.iterdir())
    done = len(checkpoint_log(out / "checkpoint.json"))
    # The hint is the real command: the same arguments, resuming in the run's directory.
    hint = shlex.split(err.rpartition("continue with: ")[2])
    assert hint[:2] == ["dtcc", "evolve"] and hint[-3:] == ["--out", str(out), "--resume"]
    at = hint.index("--generations")
    hint[at + 1] = str(done)  # end one generation after the interrupted one
    resumed = _dtcc(*hint[1:])
    assert resumed.returncode == 0, resumed.stderr
    reference = tmp_path / "ref"
    whole = _dtcc("evolve", str(case.write(tmp_path, reference, done)), "--quiet")
    assert whole.returncode == 0, whole.stderr
    assert _state(out) == _state(reference)
    assert (out / case.artefact).is_file()


@KINDS
def test_scheduler_local_is_the_two_worker_run(case: Case, tmp_path: Path) -> None:
    runs = {}
    for name, extra in (("processes", ()), ("dask", ("--scheduler", "local"))):
        out = tmp_path / name
        done = _dtcc("evolve", str(case.write(tmp_path, out, 1)), "--workers", "2", "--quiet",
                     *extra)
        assert done.returncode == 0, done.stderr
        runs[name] = _state(out)
    assert runs["processes"] == runs["dask"]


@KINDS
def test_an_unreachable_scheduler_is_one_line_before_the_directory_is_touched(
        case: Case, tmp_path: Path) -> None:
    out = tmp_path / "run"
    config = case.write(tmp_path, out, 1)
    started = time.monotonic()
    err = _one_line(_dtcc("evolve", str(config), "--scheduler", "tcp://127.0.0.1:1", "--quiet"))
    assert "cannot reach the Dask scheduler" in err and time.monotonic() - started < 60
    assert not out.exists()
    config.write_text(config.read_text().replace("[run]\n", '[run]\nscheduler = "tcp://::"\n'))
    assert "scheduler" in _one_line(_dtcc("evolve", str(config), "--quiet"))


@KINDS
def test_the_shared_flags_mean_the_same_for_every_kind(case: Case, tmp_path: Path) -> None:
    config = case.write(tmp_path, tmp_path / "unused", 5)
    out = tmp_path / "flags"
    args = ("evolve", str(config), "--generations", "1", "--seed", "7", "--out", str(out))
    done = _dtcc(*args, "--quiet")
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # --quiet: no progress
    assert not (tmp_path / "unused").exists()
    log = checkpoint_log(out / "checkpoint.json")
    assert [row["generation"] for row in log] == [0, 1]  # N = 1 after the initial one
    recorded = (out / "config.toml").read_text()
    assert "seed = 7" in recorded and "generations = 1" in recorded
    assert "already holds a run" in _one_line(_dtcc(*args, "--quiet"))
    again = _dtcc(*args, "--quiet", "--force")
    assert again.returncode == 0, again.stderr
    tested = _dtcc("test", str(out / case.artefact), "--json", "--episodes", "2",
                   *case.test_args)
    assert tested.returncode == 0, tested.stderr
    figures = json.loads(tested.stdout)
    assert {"mean", "std", "episodes", "seed"} <= figures.keys(), figures
    assert figures["mean"] is not None
