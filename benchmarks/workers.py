"""Worker scaling: the same paper-scale CartPole search with 1 and with 2 worker processes.

    python benchmarks/workers.py --generations 5

Table 3.4's orthogonal setup (200 individuals, 1024-codon genotypes, 10 training episodes
each) for a few generations. Because every draw is keyed by (seed, generation, individual)
both runs compute exactly the same search (asserted on the best policy and on every log
column but the times); the script reports the wall-time ratio, the median over
``--repeats``, and writes ``workers.json`` under ``runs/benchmarks/results/`` (or the
tracked ``benchmarks/results/`` with ``--write``). Each run is ``dtcc evolve … --quiet`` in a
subprocess; the time compared is the search's, the last ``seconds`` of its ``log.csv``
(the final test and simplification after it are the same work for both worker counts).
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


def timed_run(generations: int, workers: int, seed: int) -> tuple[float, dict[str, object]]:
    """One run with ``workers`` processes: its seconds, and what must not depend on them."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        dtcc_evolve(CONFIG, seed, out, "--generations", str(generations),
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--generations", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    add_write_flag(parser)
    args = parser.parse_args()
    ratios, one, two = [], [], []
    for _ in range(args.repeats):
        t1, r1 = timed_run(args.generations, 1, args.seed)
        t2, r2 = timed_run(args.generations, 2, args.seed)
        assert r1 == r2, "1 and 2 workers must compute the same search"
        one.append(t1)
        two.append(t2)
        ratios.append(t1 / t2)
        print(f"1 worker {t1:.1f} s, 2 workers {t2:.1f} s, ratio {t1 / t2:.2f} "
              f"({r1['env_steps']} env steps)")
    result = {"config": str(CONFIG.name), "generations": args.generations,
              "repeats": args.repeats, "seconds_1": statistics.median(one),
              "seconds_2": statistics.median(two), "speedup": statistics.median(ratios),
              "env_steps": r1["env_steps"], "seconds_1_runs": one, "seconds_2_runs": two,
              "speedup_runs": ratios}
    save("workers.json", result, args.write)
    print(f"speedup={result['speedup']:.2f}")


if __name__ == "__main__":
    main()
