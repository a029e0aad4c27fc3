"""What the user feels: one whole ``dtcc evolve`` (search, test, simplify, compile) per backend.

    python benchmarks/whole_run.py --write                  # examples/quick/cartpole.toml
    python benchmarks/whole_run.py examples/quick/mountaincar.toml --write

The config runs twice through the CLI in a subprocess, one worker, once with
``[fitness] backend = "gymnasium"`` and once with ``"native"`` (a copy of the config with
that one line changed), same seed. Both runs must end with the same best policy (asserted:
tree and metrics), so they did the same work. Reported per backend: wall seconds and the
subprocess' CPU seconds (user + system, robust when other jobs share the cores). Then each
backend runs once more with ``generations = 0`` (imports, kernel load, the first
population, test, simplification, outputs): the part of a run that does not grow with its
length, and with it the ceiling of the ratio (gymnasium's whole run over native's fixed
part). Last line ``whole_run_speedup=<gymnasium/native CPU>``. Writes
``whole_run_<config>.json``.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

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


def run(config: Path, seed: int, out: Path) -> dict[str, float]:
    """Wall and CPU seconds of one ``dtcc evolve`` subprocess."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", "from dtcc.cli import main; raise "
                           "SystemExit(main())", "evolve", str(config), "--seed", str(seed),
                           "--out", str(out), "--quiet", "--workers", "1"],
                          capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode:
        raise SystemExit(f"dtcc evolve failed:\n{done.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_seconds": round(wall, 2), "cpu_seconds": round(cpu, 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", type=Path, nargs="?",
                        default=Path("examples/quick/cartpole.toml"))
    parser.add_argument("--seed", type=int, default=0)
    add_write_flag(parser)
    args = parser.parse_args()
    report: dict[str, Any] = {"benchmark": "whole_run", "config": str(args.config),
                              "seed": args.seed, "command": command()}
    policies = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for backend in ("gymnasium", "native"):
            out = folder / f"run-{backend}"
            report[backend] = run(_with_backend(args.config, backend, folder), args.seed, out)
            policy = json.loads((out / "best.policy.json").read_text())
            policies[backend] = (policy["tree"], policy["metrics"])
            print(f"{backend:>9}: {report[backend]['wall_seconds']:7.1f} s wall, "
                  f"{report[backend]['cpu_seconds']:7.1f} s CPU", flush=True)
        for backend in ("gymnasium", "native"):
            fixed = run(_with_backend(args.config, backend, folder, 0), args.seed,
                        folder / f"fixed-{backend}")
            report[backend]["fixed_cpu_seconds"] = fixed["cpu_seconds"]
            print(f"{backend:>9}: {fixed['cpu_seconds']:7.1f} s CPU with 0 generations",
                  flush=True)
    assert policies["gymnasium"] == policies["native"], "the two backends' runs differ"
    report["same_policy"] = True
    report["whole_run_speedup"] = (report["gymnasium"]["cpu_seconds"]
                                   / report["native"]["cpu_seconds"])
    report["speedup_ceiling"] = (report["gymnasium"]["cpu_seconds"]
                                 / report["native"]["fixed_cpu_seconds"])
    report["provenance"] = provenance()
    save(f"whole_run_{args.config.stem}.json", report, args.write)
    print(f"ceiling with free native search: {report['speedup_ceiling']:.1f}")
    print(f"whole_run_speedup={report['whole_run_speedup']:.1f}")


if __name__ == "__main__":
    main()
