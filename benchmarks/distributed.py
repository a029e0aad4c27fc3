"""Dask's cost on one machine, and what a full Table 3.6 run would take on a cluster.

    python benchmarks/distributed.py --generations 2

The thesis' LunarLander setup (``examples/lunarlander_oblique.toml``, Table 3.6: 100 trees,
up to 1 000 training episodes each with early stopping) for a few generations, run as
``dtcc evolve … --workers 2`` twice on the same 2 cores: with local worker processes, and
with ``--scheduler local`` (a 2-worker Dask ``LocalCluster``). Both runs are asserted to
compute the same search (best policy and every log column but the times). The time compared
is the search's (the last ``seconds`` of ``log.csv``), which includes starting the workers
(forked processes; the LocalCluster's scheduler, dashboard and spawned worker processes);
the final test after the search is the same work for both. With ``--repeats`` the order
alternates and the median ratio is kept. The last line is ``dask_overhead=<dask/local>``
(goal ≤ 1.10).

It also records the CPU seconds of each whole command (its process and all its workers),
and from the local run's estimates a full Table 3.6 run (101 generations of 100
evaluations) on 10 and 100 workers: a generation on W workers takes at least
ceil(100 / W) times the mean CPU seconds of one evaluation measured here (CPU time, because
the cores were shared with other work), plus Dask's measured overhead per generation. It
is a lower bound: evaluations vary (on 100 workers the slowest one of a generation sets its
time) and later trees land rather than crash, so their episodes last longer than those of
these first generations.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import statistics
import tempfile
from pathlib import Path
from typing import Any

from results_io import add_write_flag, children_cpu, dtcc_evolve, save

CONFIG = Path(__file__).resolve().parent.parent / "examples" / "lunarlander_oblique.toml"
FULL_GENERATIONS = 101  # Table 3.6: 100 generations after the initial population
POPULATION = 100
WORKERS = 2


def timed_run(generations: int, seed: int, *options: str) -> tuple[list[float], dict[str, Any]]:
    """One ``dtcc evolve`` on 2 workers: cumulative seconds per generation (and, last, the CPU
    seconds of the whole command: its process and every worker process), and the search."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        cpu = children_cpu()
        dtcc_evolve(CONFIG, seed, out, "--generations", str(generations),
                    "--workers", str(WORKERS), *options)
        cpu = children_cpu() - cpu
        best = json.loads((out / "best.policy.json").read_text())
        with (out / "log.csv").open(newline="") as handle:
            rows = list(csv.DictReader(handle))
    seconds = [float(row["seconds"]) for row in rows] + [cpu]
    log = [{k: v for k, v in row.items() if k != "seconds"} for row in rows]
    return seconds, {"metrics": best["metrics"], "tree": best["tree"], "log": log,
                     "evaluations": sum(int(row["evaluations"]) for row in log),
                     "env_steps": sum(int(float(row["env_steps"])) for row in log)}


def estimate(per_evaluation: float, overhead: float) -> dict[str, float]:
    """Lower bounds on a full Table 3.6 run's hours on 10 and 100 workers."""
    return {f"hours_{w}_workers": FULL_GENERATIONS * (math.ceil(POPULATION / w) * per_evaluation
                                                      + overhead) / 3600
            for w in (10, 100)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--generations", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    add_write_flag(parser)
    args = parser.parse_args()
    local_runs: list[list[float]] = []
    dask_runs: list[list[float]] = []
    ratios: list[float] = []
    cpu_local: list[float] = []
    cpu_dask: list[float] = []
    for repeat in range(args.repeats):
        order = ("local", "dask") if repeat % 2 == 0 else ("dask", "local")
        done = {kind: timed_run(args.generations, args.seed,
                                *(("--scheduler", "local") if kind == "dask" else ()))
                for kind in order}
        (local, search), (dask, again) = done["local"], done["dask"]
        assert search == again, "local processes and Dask must compute the same search"
        local_runs.append(local[:-1])
        dask_runs.append(dask[:-1])
        cpu_local.append(local[-1])
        cpu_dask.append(dask[-1])
        ratios.append(dask[-2] / local[-2])
        print(f"local processes {local[-2]:.1f} s, Dask LocalCluster {dask[-2]:.1f} s, "
              f"ratio {ratios[-1]:.3f} ({search['evaluations']} evaluations, "
              f"{search['env_steps']} env steps; CPU {local[-1]:.1f} s and {dask[-1]:.1f} s)")
    local_s = statistics.median(run[-1] for run in local_runs)
    dask_s = statistics.median(run[-1] for run in dask_runs)
    generations = args.generations + 1
    # CPU seconds, not wall x workers: the cores were shared with other work. They include
    # the final test and simplification, so they overstate an evaluation by a little.
    per_evaluation = statistics.median(cpu_local) / search["evaluations"]
    overhead = max(0.0, (dask_s - local_s) / generations)
    result = {"config": CONFIG.name, "generations": generations, "workers": WORKERS,
              "repeats": args.repeats, "evaluations": search["evaluations"],
              "env_steps": search["env_steps"], "seconds_local": local_s,
              "seconds_dask": dask_s, "dask_overhead": statistics.median(ratios),
              "ratios": ratios, "seconds_local_per_generation": local_runs,
              "seconds_dask_per_generation": dask_runs,
              "cpu_seconds_local": cpu_local, "cpu_seconds_dask": cpu_dask,
              "cpu_overhead": statistics.median(cpu_dask) / statistics.median(cpu_local),
              "cpu_seconds_per_evaluation": per_evaluation,
              "dask_seconds_per_generation": overhead,
              "estimate_full_run": estimate(per_evaluation, overhead)}
    save("distributed.json", result, args.write)
    hours = result["estimate_full_run"]
    print(f"per evaluation {per_evaluation:.2f} CPU s; full Table 3.6 run (101 x 100 "
          f"evaluations) at least {hours['hours_10_workers']:.2f} h on 10 workers, "
          f"{hours['hours_100_workers']:.2f} h on 100 workers")
    print(f"dask_overhead={result['dask_overhead']:.3f}")


if __name__ == "__main__":
    main()
