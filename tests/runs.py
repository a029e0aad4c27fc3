"""Shared helpers for tests that start, kill, interrupt and compare ``dtcc evolve`` runs."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

LONG_RUN = 100_000
"""Generations of a run that a test signals: it must still be running when the signal lands
(with the native kernels and compiled mapping, tens of tiny generations can end first)."""


def tiny_cartpole(path: Path, out: Path, *, n_p: int = 4, generations: int = 1,
                  workers: int = 1, genotype_length: int = 100) -> Path:
    """Write a CartPole config small enough for a test run (seconds) and return its path."""
    path.write_text(f"""
[task]
env = "CartPole-v1"
[grammar]
path = "cartpole_orthogonal.bnf"
[ge]
n_p = {n_p}
genotype_length = {genotype_length}
[fitness]
episodes = 2
[test]
episodes = 2
[run]
generations = {generations}
workers = {workers}
out = "{out}"
""")
    return path


def checkpoint_log(checkpoint: Path) -> list[dict[str, Any]]:
    """The log rows a checkpoint counts (``log.jsonl`` beside it; inline in format /2)."""
    data = json.loads(checkpoint.read_text())
    if "log" in data:
        return list(data["log"])
    with (checkpoint.parent / "log.jsonl").open() as handle:
        lines = [line for _, line in zip(range(data["log_rows"]), handle, strict=False)]
    assert len(lines) == data["log_rows"], "log.jsonl lacks rows its checkpoint counts"
    return [json.loads(line) for line in lines]


def final_state(run: Path) -> dict[str, Any]:
    """A checkpoint's search state without wall-clock times (which differ between runs)."""
    data = json.loads((run / "checkpoint.json").read_text())
    state = dict(data["state"])
    state["log"] = [{k: v for k, v in row.items() if k != "seconds"}
                    for row in checkpoint_log(run / "checkpoint.json")]
    return state


def _start(config: Path) -> subprocess.Popen[str]:
    cmd = [sys.executable, "-m", "dtcc.cli", "evolve", str(config), "--quiet"]
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _wait_for_checkpoint(proc: subprocess.Popen[str], checkpoint: Path) -> None:
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if checkpoint.exists() and checkpoint_log(checkpoint):
            return
        time.sleep(0.01)


def kill_after_first_checkpoint(config: Path, checkpoint: Path) -> int:
    """SIGKILL a run once its first checkpoint exists; the generations it had logged."""
    proc = _start(config)
    _wait_for_checkpoint(proc, checkpoint)
    assert proc.poll() is None, "the run ended before it could be killed mid-way"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    return len(checkpoint_log(checkpoint))


def interrupt_after_first_checkpoint(config: Path, checkpoint: Path) -> tuple[int, str]:
    """Send Ctrl-C (SIGINT) once the first checkpoint exists; the exit status and stderr."""
    proc = _start(config)
    _wait_for_checkpoint(proc, checkpoint)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


ConfigMaker = Callable[..., Path]


def resume_extends_exactly(make_config: ConfigMaker, tmp_path: Path) -> bool:
    """Run 4 generations whole, and 2 then resumed to 4; whether the states are equal."""
    from dtcc.config import load
    from dtcc.kinds.registry import evolve
    from dtcc.run import RunDir

    whole = load(make_config(tmp_path, generations=4, out="whole"))
    evolve(whole, RunDir(whole.run.out))
    short = load(make_config(tmp_path, generations=2, out="part"))
    evolve(short, RunDir(short.run.out))
    longer = load(make_config(tmp_path, generations=4, out="part"))
    outcome = evolve(longer, RunDir(longer.run.out), resume=True)
    assert outcome.finished
    return final_state(tmp_path / "whole") == final_state(tmp_path / "part")


def killed_and_resumed(make_config: ConfigMaker, tmp_path: Path, n_p: int = 16,
                       generations: int = 16) -> tuple[dict[str, Any], dict[str, Any]]:
    """An uninterrupted run and one SIGKILLed mid-way then resumed: their best policies.

    Also asserts that the two runs end in the same search state (any run kind: the
    checkpoint format is shared).
    """
    from dtcc.cli import main

    reference = make_config(tmp_path, n_p=n_p, generations=generations, out="ref")
    assert main(["evolve", str(reference), "--quiet"]) == 0
    killed = make_config(tmp_path, n_p=n_p, generations=generations, out="killed")
    generations_done = kill_after_first_checkpoint(killed, tmp_path / "killed" / "checkpoint.json")
    assert generations_done < generations + 1
    assert main(["evolve", str(killed), "--resume", "--quiet"]) == 0
    assert final_state(tmp_path / "ref") == final_state(tmp_path / "killed")
    return (json.loads((tmp_path / "ref" / "best.policy.json").read_text()),
            json.loads((tmp_path / "killed" / "best.policy.json").read_text()))
