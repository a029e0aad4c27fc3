"""Shared helpers for tests that start, kill, interrupt and compare ``dtcc evolve`` runs."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any


def final_state(run: Path) -> dict[str, Any]:
    """A checkpoint's search state without wall-clock times (which differ between runs)."""
    data = json.loads((run / "checkpoint.json").read_text())
    state = {key: data[key] for key in ("ge", "umda", "best") if key in data}
    state["log"] = [row[:-1] for row in data["log"]]
    return state


def _start(config: Path) -> subprocess.Popen[str]:
    cmd = [sys.executable, "-m", "dtcc.cli", "evolve", str(config), "--quiet"]
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _wait_for_checkpoint(proc: subprocess.Popen[str], checkpoint: Path) -> None:
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if checkpoint.exists() and json.loads(checkpoint.read_text())["log"]:
            return
        time.sleep(0.01)


def kill_after_first_checkpoint(config: Path, checkpoint: Path) -> int:
    """SIGKILL a run once its first checkpoint exists; the generations it had logged."""
    proc = _start(config)
    _wait_for_checkpoint(proc, checkpoint)
    assert proc.poll() is None, "the run ended before it could be killed mid-way"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    return len(json.loads(checkpoint.read_text())["log"])


def interrupt_after_first_checkpoint(config: Path, checkpoint: Path) -> tuple[int, str]:
    """Send Ctrl-C (SIGINT) once the first checkpoint exists; the exit status and stderr."""
    proc = _start(config)
    _wait_for_checkpoint(proc, checkpoint)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err
