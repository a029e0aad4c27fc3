"""Worker scaling: the same paper-scale CartPole search with 1 and with 2 worker processes.

    python benchmarks/workers.py --generations 5

Table 3.4's orthogonal setup (200 individuals, 1024-codon genotypes, 10 training episodes
each) for a few generations. Because every draw is keyed by (seed, generation, individual)
both runs compute exactly the same search (asserted); the script reports the wall-time
ratio, the median over ``--repeats``, and writes ``benchmarks/results/workers.json``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from dtcc.config import load
from dtcc.evolve import evolve
from dtcc.workspace import RunDir

CONFIG = Path(__file__).resolve().parent.parent / "examples" / "cartpole_orthogonal.toml"


def timed_run(generations: int, workers: int, seed: int) -> tuple[float, dict[str, object]]:
    config = load(CONFIG)
    with tempfile.TemporaryDirectory() as tmp:
        run = replace(config.run, generations=generations, workers=workers, seed=seed,
                      out=str(Path(tmp) / "run"))
        start = time.perf_counter()
        outcome = evolve(replace(config, run=run), RunDir(run.out))
        seconds = time.perf_counter() - start
    assert outcome.best is not None
    steps = sum(r.env_steps for r in outcome.rows)
    return seconds, {"best": outcome.best.fitness, "phenotype": outcome.best.phenotype,
                     "env_steps": steps}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--generations", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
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
              "env_steps": r1["env_steps"]}
    out = Path(__file__).parent / "results" / "workers.json"
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"speedup={result['speedup']:.2f}")


if __name__ == "__main__":
    main()
