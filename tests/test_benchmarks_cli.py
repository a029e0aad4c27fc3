"""Benchmarks never replace a tracked results file unless asked (``--write``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BENCHMARKS = ROOT / "benchmarks"
# benchmarks/fidelity.py has another owner and its own rules; results_io.py and
# c_reference.py are helpers, not benchmarks.
SCRIPTS = sorted(p.name for p in BENCHMARKS.glob("*.py")
                 if p.name not in ("fidelity.py", "results_io.py", "c_reference.py"))


def _run(args: list[str], scratch: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "DTCC_BENCH_SCRATCH": str(scratch)}
    return subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=300, env=env)


def test_a_benchmark_without_write_leaves_the_tracked_results_alone(tmp_path: Path) -> None:
    tracked = BENCHMARKS / "results" / "mapping.json"
    before = tracked.read_bytes()
    stamp = tracked.stat().st_mtime_ns
    done = _run(["benchmarks/mapping.py", "--n", "4", "--length", "64", "--repeats", "5",
                 "--seconds", "0"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert tracked.read_bytes() == before and tracked.stat().st_mtime_ns == stamp
    written = json.loads((tmp_path / "mapping.json").read_text())
    assert written["genotypes"] == 4 and written["provenance"]["git_commit"]
    assert "--write replaces the tracked results" in done.stdout


@pytest.mark.parametrize("script", SCRIPTS)
def test_every_benchmark_offers_write(script: str, tmp_path: Path) -> None:
    done = _run([f"benchmarks/{script}", "--help"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "--write" in done.stdout
    source = (BENCHMARKS / script).read_text()
    # A benchmark may write scratch files (a config variant, checkpoints it times), but a
    # results file only through results_io.save, which honours --write.
    assert "json.dump(" not in source and '"results"' not in source, (
        f"{script} writes a results file itself; results go through results_io.save")


def test_continuous_runs_has_a_default_config(tmp_path: Path) -> None:
    # The README runs it without arguments; --help shows the default it then uses.
    done = _run(["benchmarks/continuous_runs.py", "--help"], tmp_path)
    assert "examples/quick/mountaincar_continuous.toml" in done.stdout
