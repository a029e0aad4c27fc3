"""Run a config for several seeds and compare the tested best policies with Table 3.7.

    python benchmarks/quick_runs.py examples/quick/cartpole.toml --seeds 0 1 2

Each seed is a complete ``dtcc evolve`` (search, 100-episode greedy test, simplification)
through the Python API; the script prints one row per seed, the mean ± std over seeds next
to the thesis' figures, and writes ``benchmarks/results/quick_<stem>.json``.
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
from dtcc.finish import finish
from dtcc.workspace import RunDir, grammar_for, task_for

# Table 3.7 (10 runs each): mean/std of the best solutions' training and test scores.
TABLE_3_7 = {
    ("CartPole-v1", "orthogonal"): (499.75, 0.55, 497.34, 5.19, "100%"),
    ("CartPole-v1", "oblique"): (500.00, 0.00, 495.66, 12.27, "90%"),
    ("MountainCar-v0", "orthogonal"): (-110.62, 4.57, -108.16, 6.20, "70%"),
    ("MountainCar-v0", "oblique"): (-107.90, 3.09, -110.31, 4.39, "50%"),
    ("LunarLander-v3", "oblique"): (255.58, 14.58, 213.09, 18.73, "100%"),
}


def run_seed(config_path: Path, seed: int, workers: int | None) -> dict[str, object]:
    config = load(config_path)
    with tempfile.TemporaryDirectory() as tmp:
        run = replace(config.run, seed=seed, out=str(Path(tmp) / "run"),
                      workers=workers or config.run.workers)
        config = replace(config, run=run)
        task = task_for(config)
        grammar = grammar_for(config, task)
        start = time.perf_counter()
        outcome = evolve(config, RunDir(run.out))
        assert outcome.best is not None
        done = finish(config, RunDir(run.out), task, grammar, outcome.best, outcome.rows)
        seconds = time.perf_counter() - start
    m = done.policy.metrics
    s = done.simplified.after
    return {"seed": seed, "seconds": round(seconds, 1), "train_mean": m["train_mean"],
            "test_mean": m["test_mean"], "test_std": m["test_std"],
            "solved": m["solved"], "solved_share": m["solved_share"],
            "M": m["complexity_M"], "M_simplified": s.complexity_M,
            "splits_simplified": s.splits}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("config", type=Path)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    config = load(args.config)
    rows = []
    for seed in args.seeds:
        row = run_seed(args.config, seed, args.workers)
        rows.append(row)
        print(json.dumps(row))
    kind = "oblique" if "oblique" in config.grammar.path else "orthogonal"
    reference = TABLE_3_7.get((config.task.env, kind))
    tests = [float(r["test_mean"]) for r in rows]  # type: ignore[arg-type]
    summary = {
        "config": str(args.config), "env": config.task.env, "grammar": config.grammar.path,
        "population": config.ge.n_p, "generations": config.run.generations,
        "runs": rows,
        "test_mean_over_seeds": statistics.fmean(tests),
        "test_std_over_seeds": statistics.pstdev(tests),
        "runs_solved": sum(bool(r["solved"]) for r in rows),
        "median_seconds": statistics.median(float(r["seconds"]) for r in rows),  # type: ignore[arg-type]
        "table_3_7": reference,
    }
    out = Path(__file__).parent / "results" / f"quick_{args.config.stem}.json"
    out.write_text(json.dumps(summary, indent=2) + "\n")
    print(f"{config.task.env} {kind}: test {summary['test_mean_over_seeds']:.2f} ± "
          f"{summary['test_std_over_seeds']:.2f} over {len(rows)} seeds, "
          f"{summary['runs_solved']}/{len(rows)} solved, median {summary['median_seconds']} s")
    if reference:
        print(f"Table 3.7 (10 runs, full scale): test {reference[2]} ± {reference[3]}, "
              f"solved {reference[4]}")


if __name__ == "__main__":
    main()
