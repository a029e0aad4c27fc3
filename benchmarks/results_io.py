"""Where a benchmark writes its results, the provenance stamped into them, and its CLI runs.

The files in ``benchmarks/results/`` are tracked: the README's figures come from them. A
benchmark run replaces one only when asked (``--write``); otherwise it writes the same
JSON under ``runs/benchmarks/results/`` (ignored by git; the environment variable
``DTCC_BENCH_SCRATCH`` names another folder), so trying a benchmark never changes a
published figure by accident.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
TRACKED = ROOT / "benchmarks" / "results"
SCRATCH = Path(os.environ.get("DTCC_BENCH_SCRATCH", ROOT / "runs" / "benchmarks" / "results"))


def add_write_flag(parser: argparse.ArgumentParser) -> None:
    """``--write``: replace the tracked results file instead of writing the scratch copy."""
    parser.add_argument(
        "--write", action="store_true",
        help="replace the tracked file in benchmarks/results/ (default: write "
             "runs/benchmarks/results/ and leave the tracked results alone)")


def results_path(name: str, write: bool) -> Path:
    """The file a run writes: tracked with ``--write``, the scratch copy otherwise."""
    return (TRACKED if write else SCRATCH) / name


def read_results(name: str, write: bool) -> dict[str, Any]:
    """The current content of the file a run would write (``{}`` if none), for merging."""
    path = results_path(name, write)
    if not path.exists() and not write and (TRACKED / name).exists():
        path = TRACKED / name  # merge onto the published file, but write the scratch copy
    return dict(json.loads(path.read_text())) if path.exists() else {}


def provenance() -> dict[str, Any]:
    """The git commit the benchmark ran at, whether dtcc/ had edits, interpreter and load.

    The load average says how shared the 2 cores were while the timings were taken.
    """
    def git(*args: str) -> str:
        done = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)
        return done.stdout.strip() if done.returncode == 0 else ""

    return {"git_commit": git("rev-parse", "HEAD") or None,
            "dtcc_uncommitted_changes": bool(git("status", "--porcelain", "--", "dtcc")),
            "python": platform.python_version(), "machine": platform.machine(),
            "cpus": os.cpu_count(), "load_average_at_end": list(os.getloadavg())}


def command() -> str:
    """The command line that made these results, as the README shows it (no ``--write``)."""
    script = Path(sys.argv[0]).resolve()
    shown = script.relative_to(ROOT) if script.is_relative_to(ROOT) else script
    return " ".join(["python", str(shown), *(a for a in sys.argv[1:] if a != "--write")])


def save(name: str, data: dict[str, Any], write: bool, path: Path | None = None,
         stamp: bool = True) -> Path:
    """Write ``data`` (plus ``command`` and ``provenance``) atomically; print where it went.

    ``path`` (a benchmark's ``--out``) overrides where ``write`` says; ``stamp=False`` for a
    file whose parts carry their own command and provenance.
    """
    path = results_path(name, write) if path is None else path
    path.parent.mkdir(parents=True, exist_ok=True)
    body = dict(data)
    if stamp:
        body.setdefault("command", command())
        body.setdefault("provenance", provenance())
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as handle:
        json.dump(body, handle, indent=2)
        handle.write("\n")
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)
    shown = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
    tracked = path.parent == TRACKED
    print(f"wrote {shown}" + ("" if tracked else "  (--write replaces the tracked results)"))
    return path


def children_cpu() -> float:
    """CPU seconds of this process's finished children (a CLI run and all its workers)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def dtcc_evolve(config: Path, seed: int, out: Path, *options: str) -> float:
    """``dtcc evolve CONFIG --seed S --out OUT --quiet OPTIONS…`` as a user runs it; seconds.

    The CLI runs in a subprocess of this interpreter (what ``dtcc`` is installed into), so a
    benchmark measures the user's command and depends on no internal API.
    """
    command = [sys.executable, "-c", "from dtcc.cli import main; raise SystemExit(main())",
               "evolve", str(config), "--seed", str(seed), "--out", str(out), "--quiet",
               *options]
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{config} seed {seed}: dtcc evolve exited {done.returncode}:\n"
                         f"{done.stderr[-2000:]}")
    return seconds


def read_run(out: Path) -> dict[str, Any]:
    """The figures of a finished run directory: best and simplified metrics, log totals."""
    best = json.loads((out / "best.policy.json").read_text())["metrics"]
    simple = json.loads((out / "simplified.policy.json").read_text())["metrics"]
    with (out / "log.csv").open(newline="") as handle:
        log = list(csv.DictReader(handle))
    return {"generations_logged": len(log),
            "search_seconds": float(log[-1]["seconds"]) if log else 0.0,
            "env_steps": sum(int(float(row.get("env_steps") or 0)) for row in log),
            "train_mean": best["train_mean"], "test_mean": best["test_mean"],
            "test_std": best["test_std"], "solved": best["solved"],
            "solved_share": best["solved_share"], "M": best["complexity_M"],
            "splits": best["splits"], "M_simplified": simple["complexity_M"],
            "splits_simplified": simple["splits"],
            "simplified_test_mean": simple["test_mean"],
            "outputs": sorted(p.name for p in out.glob("policy.*"))}
