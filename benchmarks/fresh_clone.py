"""Time what a new user and CI meet on a fresh clone: ``.ci/run``, the suite, the first runs.

    python benchmarks/fresh_clone.py --write

Clones the current commit into a temporary folder (no files of this checkout come along),
runs its ``.ci/run`` (a new virtual environment, a non-editable install, ruff, mypy and the
README's test command) and then, in that environment, the quick start as a new user types
it from the clone: ``dtcc evolve examples/quick/cartpole.toml`` twice (the suite has already
compiled the native kernels, so both load them from numba's cache), then once more with an
empty numba cache (a new machine's first run, kernel compile included). The README's install
and quick-start times are these numbers; the load average says how shared the 2 cores were.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

from results_io import ROOT, add_write_flag, save


def _timed(command: list[str], cwd: Path, env: dict[str, str] | None = None
           ) -> tuple[float, subprocess.CompletedProcess[str]]:
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True, env=env)
    return time.perf_counter() - start, done


def _suite_figures(output: str) -> dict[str, Any]:
    """pytest's closing line: passed, deselected and the suite's own seconds."""
    found = re.findall(r"(\d+) passed(?:, \d+ skipped)?(?:, (\d+) deselected)?[^\n]* in "
                       r"([\d.]+)s", output)
    if not found:
        return {}
    passed, deselected, seconds = found[-1]
    return {"passed": int(passed), "deselected": int(deselected or 0),
            "suite_seconds": float(seconds)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_write_flag(parser)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="dtcc-fresh-") as tmp:
        clone = Path(tmp) / "dtcc"
        subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
        ci_seconds, ci = _timed(["bash", ".ci/run"], clone, {**os.environ, "CI": "true"})
        if ci.returncode != 0:
            raise SystemExit(f".ci/run failed ({ci.returncode}):\n{ci.stdout[-3000:]}\n"
                             f"{ci.stderr[-3000:]}")
        dtcc = str(clone / ".ci-venv" / "bin" / "dtcc")
        runs = []
        # The suite has compiled the kernels into the clone's environment by now, so the
        # first two runs load them from numba's cache; the third points numba at an empty
        # cache folder: what the very first run on a new machine costs, compile included.
        empty = Path(tmp) / "empty-numba-cache"
        attempts = [("after .ci/run", None), ("again", None),
                    ("first ever (empty numba cache)",
                     {**os.environ, "NUMBA_CACHE_DIR": str(empty)})]
        for attempt, env in attempts:
            out = clone / "runs" / f"quick_cartpole_{len(runs)}"
            seconds, done = _timed([dtcc, "evolve", "examples/quick/cartpole.toml", "--out",
                                    str(out), "--quiet"], clone, env)
            if done.returncode != 0:
                raise SystemExit(f"quick start failed:\n{done.stderr[-2000:]}")
            runs.append({"run": attempt, "seconds": round(seconds, 1)})
    save("fresh_clone.json", {"ci_seconds": round(ci_seconds, 1), **_suite_figures(ci.stdout),
                              "quick_start": runs}, args.write)
    print(f"fresh_clone ci={ci_seconds:.0f}s quick_start={runs[0]['seconds']}s/"
          f"{runs[1]['seconds']}s first_ever={runs[2]['seconds']}s")


if __name__ == "__main__":
    main()
