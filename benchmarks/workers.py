"""Worker scaling: the same paper-scale CartPole search with 1 and with 2 worker processes.

    python benchmarks/workers.py --generations 20 --repeats 3

Table 3.4's orthogonal setup (200 individuals, 1024-codon genotypes, 10 training episodes
each, the thesis settings) for a few generations. Because every draw is keyed by (seed,
generation, individual) both runs compute exactly the same search (asserted on the best
policy and on every log column but the times). Each run is ``dtcc evolve … --quiet`` in a
subprocess, the two worker counts in alternating order over the repeats; the time compared
is the search's, the last ``seconds`` of its ``log.csv`` (the final test and simplification
after it are the same work for both worker counts).

The search runs on the gymnasium backend (``[fitness] backend = "gymnasium"``, written into a
copy of the config): that is the loop workers exist for (Box2D tasks, any environment without
a native twin) and the one the earlier 1.47x was measured on. CartPole's native kernels do a
Table 3.4 generation in about 15 ms, half of it the parent's GE; the same pair of runs on
them is reported too (``native_*``), for what it says about small generations, not as the
scaling figure. The last line is ``worker_scaling=<median over --repeats of seconds with 1
worker / seconds with 2>``; the results go to ``workers.json`` under
``runs/benchmarks/results/`` (the tracked ``benchmarks/results/`` with ``--write``).
"""

from __future__ import annotations

import argparse
import csv
import json
import statistics
import tempfile
from pathlib import Path

from results_io import add_write_flag, dtcc_evolve, save

CONFIG = Path(__file__).resolve().parent.parent / "examples" / "cartpole_orthogonal.toml"


def with_backend(config: Path, backend: str, folder: Path) -> Path:
    """A copy of ``config`` whose ``[fitness]`` table names ``backend``."""
    lines = config.read_text().splitlines()
    if any(line.strip().startswith("backend") for line in lines):
        raise SystemExit(f"{config} names a backend already; this benchmark sets it")
    at = lines.index("[fitness]") + 1
    path = folder / f"{config.stem}_{backend}.toml"
    path.write_text("\n".join([*lines[:at], f'backend = "{backend}"', *lines[at:]]) + "\n")
    return path


def timed_run(config: Path, generations: int, workers: int,
              seed: int) -> tuple[float, dict[str, object]]:
    """One run with ``workers`` processes: its seconds, and what must not depend on them."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        dtcc_evolve(config, seed, out, "--generations", str(generations),
                    "--workers", str(workers))
        best = json.loads((out / "best.policy.json").read_text())
        with (out / "log.csv").open(newline="") as handle:
            rows = list(csv.DictReader(handle))
    seconds = float(rows[-1]["seconds"])
    log = [{k: v for k, v in row.items() if k != "seconds"} for row in rows]
    steps = sum(int(float(row.get("env_steps") or 0)) for row in log)
    return seconds, {"metrics": best["metrics"],
                     "phenotype": best["provenance"].get("phenotype"), "log": log,
                     "env_steps": steps}


def pair(config: Path, generations: int, seed: int, label: str,
         two_first: bool) -> tuple[float, float, int]:
    """Seconds with 1 and with 2 workers (asserted to be the same search), and env steps.

    ``two_first`` swaps the order, so that a machine getting faster or slower over the
    repeats does not favour one worker count.
    """
    if two_first:
        t2, r2 = timed_run(config, generations, 2, seed)
        t1, r1 = timed_run(config, generations, 1, seed)
    else:
        t1, r1 = timed_run(config, generations, 1, seed)
        t2, r2 = timed_run(config, generations, 2, seed)
    assert r1 == r2, f"{label}: 1 and 2 workers must compute the same search"
    print(f"{label}: 1 worker {t1:.2f} s, 2 workers {t2:.2f} s, ratio {t1 / t2:.2f} "
          f"({r1['env_steps']} env steps)", flush=True)
    return t1, t2, int(str(r1["env_steps"]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--generations", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-native", action="store_true",
                        help="skip the native-backend pair of runs")
    add_write_flag(parser)
    args = parser.parse_args()
    one: list[float] = []
    two: list[float] = []
    native_one: list[float] = []
    native_two: list[float] = []
    steps = native_steps = 0
    with tempfile.TemporaryDirectory() as tmp:
        gymnasium = with_backend(CONFIG, "gymnasium", Path(tmp))
        native = with_backend(CONFIG, "native", Path(tmp))
        for repeat in range(args.repeats):
            two_first = repeat % 2 == 1
            t1, t2, steps = pair(gymnasium, args.generations, args.seed, "gymnasium",
                                 two_first)
            one.append(t1)
            two.append(t2)
            if not args.no_native:
                t1, t2, native_steps = pair(native, args.generations, args.seed, "native",
                                            two_first)
                native_one.append(t1)
                native_two.append(t2)
    ratios = [a / b for a, b in zip(one, two, strict=True)]
    result: dict[str, object] = {
        "config": CONFIG.name, "backend": "gymnasium", "generations": args.generations,
        "repeats": args.repeats, "seconds_1": statistics.median(one),
        "seconds_2": statistics.median(two), "speedup": statistics.median(ratios),
        "env_steps": steps, "seconds_1_runs": one, "seconds_2_runs": two,
        "speedup_runs": ratios}
    if native_one:
        native_ratios = [a / b for a, b in zip(native_one, native_two, strict=True)]
        result.update({"native_seconds_1": statistics.median(native_one),
                       "native_seconds_2": statistics.median(native_two),
                       "native_speedup": statistics.median(native_ratios),
                       "native_env_steps": native_steps,
                       "native_speedup_runs": native_ratios})
    save("workers.json", result, args.write)
    if native_one:
        print(f"native_worker_scaling={result['native_speedup']:.2f}")
    print(f"worker_scaling={result['speedup']:.2f}")


if __name__ == "__main__":
    main()
