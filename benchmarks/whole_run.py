"""What the user feels: one whole ``dtcc evolve`` (search, test, simplify, compile) per backend.

    python benchmarks/whole_run.py --write                  # examples/quick/cartpole.toml
    python benchmarks/whole_run.py examples/quick/mountaincar.toml --write

The config runs through the CLI in a subprocess, one worker, once with
``[fitness] backend = "gymnasium"`` and then once with ``"native"`` (a copy of the config
with that one line changed), same seed, ``--rounds`` times (5), after one untimed
``generations = 0`` run of each (bytecode and numba's cache written). Both runs of a round
must end with the same best policy (asserted: tree and metrics): they did the same work.
Reported per run: wall seconds and the subprocess' CPU seconds (user + system, robust when
other jobs share the cores); the ratio is the median of the rounds' ratios (the machine's
speed drifts by tens of percent over minutes, so only back-to-back runs compare). Then each
backend runs once more with ``generations = 0`` (imports, kernel load, the first
population, test, simplification, outputs): the part of a run that does not grow with its
length, and with it the ceiling of the ratio (gymnasium's whole run over native's fixed
part); and what that part is made of, each import or step in a fresh interpreter. Last
line ``whole_run_speedup=<gymnasium/native CPU>``. Writes ``whole_run_<config>.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Final

from results_io import add_write_flag, command, provenance, save

from dtcc.config import dump_toml, load


def _with_backend(config: Path, backend: str, folder: Path,
                  generations: int | None = None) -> Path:
    """A copy of ``config`` with ``[fitness] backend`` set and one worker.

    Its grammar is named by file name, so it resolves to the shipped grammar from anywhere.
    """
    cfg = load(config)
    grammar = replace(cfg.grammar, path=Path(cfg.grammar.path).name)
    length = cfg.run.generations if generations is None else generations
    cfg = replace(cfg, grammar=grammar, fitness=replace(cfg.fitness, backend=backend),
                  run=replace(cfg.run, workers=1, generations=length))
    path = folder / f"{backend}-{length}.toml"
    with path.open("w", encoding="utf-8") as handle:  # a scratch config, not a result
        handle.write(dump_toml(cfg))
    return path


# A user's Python keeps compiled bytecode; a sandbox that sets PYTHONDONTWRITEBYTECODE
# would make every run recompile dtcc's sources, a fixed cost no user pays.
_ENV: Final = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def run(config: Path, seed: int, out: Path) -> dict[str, float]:
    """Wall and CPU seconds of one ``dtcc evolve`` subprocess."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", "from dtcc.cli import main; raise "
                           "SystemExit(main())", "evolve", str(config), "--seed", str(seed),
                           "--out", str(out), "--quiet", "--workers", "1"],
                          capture_output=True, text=True, env=_ENV)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode:
        raise SystemExit(f"dtcc evolve failed:\n{done.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_seconds": round(wall, 2), "cpu_seconds": round(cpu, 2)}


BACKENDS = ("gymnasium", "native")


def _round(config: Path, seed: int, folder: Path, k: int) -> dict[str, Any]:
    """One whole run per backend, back to back; both must end with the same policy."""
    found: dict[str, Any] = {}
    policies = []
    for backend in BACKENDS:
        out = folder / f"run-{backend}-{k}"
        found[backend] = run(_with_backend(config, backend, folder), seed, out)
        policy = json.loads((out / "best.policy.json").read_text())
        policies.append((policy["tree"], policy["metrics"]))
        print(f"round {k}: {backend:>9}: {found[backend]['wall_seconds']:7.1f} s wall, "
              f"{found[backend]['cpu_seconds']:7.1f} s CPU", flush=True)
    assert policies[0] == policies[1], "the two backends' runs differ"
    found["speedup"] = found["gymnasium"]["cpu_seconds"] / found["native"]["cpu_seconds"]
    return found


# What a native run's fixed part is made of: each line in a fresh interpreter (CPU, best of 3).
_PARTS: dict[str, str] = {
    "interpreter": "pass",
    "numpy": "import numpy",
    "numba": "import numba",
    "numba and the cached kernels": ("from dtcc.rl.native.evaluator import warm_up; "
                                     "warm_up()"),
    "the fitness figure (Pillow)": (
        "from dtcc.plots import fitness_plot; import tempfile, os; "
        "fitness_plot(os.path.join(tempfile.mkdtemp(), 'f.png'), list(range(61)), "
        "[float(i) for i in range(61)], [0.5 * i for i in range(61)], 't')"),
    "the CLI with evolve mounted": "from dtcc.cli import _mount; _mount(['evolve'])",
}


def _parts() -> dict[str, float]:
    """CPU seconds of each of ``_PARTS`` (best of three fresh interpreters)."""
    found = {}
    for name, code in _PARTS.items():
        times = []
        for _ in range(3):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            subprocess.run([sys.executable, "-c", code], check=True, env=_ENV)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            times.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
        found[name] = round(min(times), 2)
        print(f"fixed part: {found[name]:5.2f} s CPU  {name}", flush=True)
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", type=Path, nargs="?",
                        default=Path("examples/quick/cartpole.toml"))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rounds", type=int, default=5,
                        help="back-to-back pairs of runs; the ratio is their median")
    add_write_flag(parser)
    args = parser.parse_args()
    report: dict[str, Any] = {"benchmark": "whole_run", "config": str(args.config),
                              "seed": args.seed, "rounds": args.rounds, "command": command()}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for backend in BACKENDS:  # untimed: bytecode and numba's cache are written now
            run(_with_backend(args.config, backend, folder, 0), args.seed, folder / backend)
        rounds = [_round(args.config, args.seed, folder, k) for k in range(args.rounds)]
        for backend in BACKENDS:
            fixed = run(_with_backend(args.config, backend, folder, 0), args.seed,
                        folder / f"fixed-{backend}")
            report[f"{backend}_fixed_cpu_seconds"] = fixed["cpu_seconds"]
            print(f"{backend:>9}: {fixed['cpu_seconds']:7.1f} s CPU with 0 generations",
                  flush=True)
    report["fixed_parts_cpu_seconds"] = _parts()
    report["rounds_measured"] = rounds
    report["same_policy"] = True  # asserted in every round
    for backend in BACKENDS:
        report[f"{backend}_cpu_seconds"] = statistics.median(
            r[backend]["cpu_seconds"] for r in rounds)
    report["whole_run_speedup"] = statistics.median(r["speedup"] for r in rounds)
    report["speedup_ceiling"] = (report["gymnasium_cpu_seconds"]
                                 / report["native_fixed_cpu_seconds"])
    report["provenance"] = provenance()
    save(f"whole_run_{args.config.stem}.json", report, args.write)
    print(f"ceiling with free native search: {report['speedup_ceiling']:.1f}")
    print(f"whole_run_speedup={report['whole_run_speedup']:.1f}")


if __name__ == "__main__":
    main()
