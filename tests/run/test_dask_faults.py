"""Faults on real Dask processes: a SIGKILLed run leaves no workers, a lost scheduler is one
error line after the last checkpoint, and ``--resume`` then ends as an uninterrupted run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.config import load
from dtcc.kinds.registry import evolve
from dtcc.run import RunDir
from tests.runs import LONG_RUN, checkpoint_log, final_state, tiny_cartpole

pytestmark = pytest.mark.e2e


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0]
    except OSError:
        return False
    return state != "Z"


def _descendants(root: int) -> set[int]:
    """Processes below ``root`` (multiprocessing's resource tracker, a singleton, excluded)."""
    parents: dict[int, int] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rpartition(")")[2].split()
        except OSError:
            continue
        parents[int(stat.parent.name)] = int(fields[1])
    found, frontier = set(), {root}
    while frontier:
        frontier = {pid for pid, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return {pid for pid in found if b"resource_tracker" not in _cmdline(pid)}


def _cmdline(pid: int) -> bytes:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def _evolve(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-m", "dtcc.cli", "evolve", *args, "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _logged(checkpoint: Path, proc: subprocess.Popen[str], rows: int = 1) -> int:
    """Wait until the run's checkpoint holds ``rows`` generations; how many it holds."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if checkpoint.exists():
            done = len(checkpoint_log(checkpoint))
            if done >= rows:
                return done
        time.sleep(0.02)
    raise AssertionError(f"no checkpoint with {rows} generations (exit {proc.poll()})")


def _reference(tmp_path: Path, generations: int) -> Path:
    config = load(tiny_cartpole(tmp_path / "ref.toml", tmp_path / "ref", n_p=16,
                                generations=generations))
    assert evolve(config, RunDir(config.run.out)).finished
    return tmp_path / "ref"


def test_sigkilled_run_leaves_no_dask_workers_and_resumes_exactly(tmp_path: Path) -> None:
    config = tiny_cartpole(tmp_path / "c.toml", tmp_path / "run", n_p=16,
                           generations=LONG_RUN, workers=2)
    proc = _evolve(str(config), "--scheduler", "local")
    _logged(tmp_path / "run" / "checkpoint.json", proc)
    workers = _descendants(proc.pid)
    assert len(workers) >= 2, "the LocalCluster's worker processes should be running"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 20
    while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not [pid for pid in workers if _alive(pid)], "workers outlived their run"
    done = len(checkpoint_log(tmp_path / "run" / "checkpoint.json"))
    assert main(["evolve", str(config), "--resume", "--generations", str(done + 1),
                 "--quiet"]) == 0  # locally: the scheduler is no part of the run
    assert final_state(tmp_path / "run") == final_state(_reference(tmp_path, done + 1))


@contextmanager
def _cluster(tmp_path: Path) -> Iterator[tuple[str, subprocess.Popen[bytes]]]:
    """``dask scheduler`` and ``dask worker`` as a user starts them; the scheduler's address."""
    file = tmp_path / "scheduler.json"
    dask = [sys.executable, "-m", "dask"]
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL,
             "start_new_session": True}
    scheduler = subprocess.Popen([*dask, "scheduler", "--scheduler-file", str(file), "--port",
                                  "0", "--no-dashboard"], **quiet)  # type: ignore[call-overload]
    worker = subprocess.Popen([*dask, "worker", "--scheduler-file", str(file), "--nworkers",
                               "1", "--nthreads", "1", "--no-dashboard"],
                              **quiet)  # type: ignore[call-overload]
    try:
        deadline = time.monotonic() + 60
        while not file.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        yield json.loads(file.read_text())["address"], scheduler
    finally:
        for proc in (worker, scheduler):
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def test_lost_scheduler_is_one_line_and_resume_ends_as_uninterrupted(tmp_path: Path) -> None:
    config = tiny_cartpole(tmp_path / "c.toml", tmp_path / "run", n_p=16, generations=LONG_RUN)
    checkpoint = tmp_path / "run" / "checkpoint.json"
    with _cluster(tmp_path) as (address, scheduler):
        proc = _evolve(str(config), "--scheduler", address)
        _logged(checkpoint, proc, rows=2)
        os.killpg(scheduler.pid, signal.SIGKILL)
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"dtcc: error: {address}: lost the Dask "
                                                   "scheduler"), err
    assert "--resume" in lines[0]
    done = len(checkpoint_log(checkpoint))
    assert 2 <= done < LONG_RUN + 1
    assert main(["evolve", str(config), "--resume", "--generations", str(done + 1),
                 "--quiet"]) == 0  # locally, without --scheduler
    assert final_state(tmp_path / "run") == final_state(_reference(tmp_path, done + 1))


@pytest.mark.slow
def test_ctrl_c_to_the_terminal_finishes_the_generation_and_closes_the_cluster(
        tmp_path: Path) -> None:
    # A terminal's Ctrl-C reaches every process of its group, the workers included.
    config = tiny_cartpole(tmp_path / "c.toml", tmp_path / "run", n_p=16, generations=LONG_RUN,
                           workers=2)
    proc = subprocess.Popen([sys.executable, "-m", "dtcc.cli", "evolve", str(config),
                             "--scheduler", "local"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    _logged(tmp_path / "run" / "checkpoint.json", proc)
    workers = _descendants(proc.pid)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "--resume" in err and "Traceback" not in err
    assert not [pid for pid in workers if _alive(pid)]
    done = len(checkpoint_log(tmp_path / "run" / "checkpoint.json"))
    assert main(["evolve", str(config), "--resume", "--generations", str(done),
                 "--quiet"]) == 0
    assert final_state(tmp_path / "run") == final_state(_reference(tmp_path, done))
