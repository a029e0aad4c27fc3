"""Run a config for several seeds through the CLI and compare the tested policies with Table 3.7.

    python benchmarks/quick_runs.py examples/quick/cartpole.toml --seeds 0 1 2
    python benchmarks/quick_runs.py examples/cartpole_orthogonal.toml --seeds 0 1 2
    python benchmarks/quick_runs.py examples/quick/lunarlander.toml --seeds 0

Each seed is one complete ``dtcc evolve CONFIG --seed S --out DIR --quiet`` in a subprocess
(search, 100-episode greedy test on unseen seeds, simplification), exactly what a user
runs; the figures are read from the run directory's ``best.policy.json`` and
``simplified.policy.json``. Seeds run one after another (each run uses the config's
workers). The script prints one row per seed and the mean ± std over seeds next to the
thesis' figures, and writes ``<config stem>.json`` (``quick_<stem>.json`` for the
``examples/quick/`` configs) under ``runs/benchmarks/results/``, or under
``benchmarks/results/`` with ``--write``, with the git commit it ran at.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import tomllib
from pathlib import Path
from typing import Any

from results_io import add_write_flag, command, dtcc_evolve, provenance, read_run, save

# Table 3.7 (10 runs each): mean/std of the best solutions' training and test scores.
TABLE_3_7 = {
    ("CartPole-v1", "orthogonal"): (499.75, 0.55, 497.34, 5.19, "100%"),
    ("CartPole-v1", "oblique"): (500.00, 0.00, 495.66, 12.27, "90%"),
    ("MountainCar-v0", "orthogonal"): (-110.62, 4.57, -108.16, 6.20, "70%"),
    ("MountainCar-v0", "oblique"): (-107.90, 3.09, -110.31, 4.39, "50%"),
    ("LunarLander-v3", "oblique"): (255.58, 14.58, 213.09, 18.73, "100%"),
}


def run_seed(config: Path, seed: int, workers: int | None, out: Path) -> dict[str, Any]:
    """One ``dtcc evolve`` of ``config`` with ``seed`` into ``out``; its figures as a row."""
    options = () if workers is None else ("--workers", str(workers))
    seconds = dtcc_evolve(config, seed, out, *options)
    return {"seed": seed, "seconds": round(seconds, 1), **read_run(out)}


def results_name(config: Path) -> str:
    """``quick_<stem>.json`` for a quick config, ``<stem>.json`` for a full-scale one."""
    return f"quick_{config.stem}.json" if config.parent.name == "quick" else f"{config.stem}.json"


def summarise(config: Path, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean ± std over seeds (population std of the seeds' test means) beside Table 3.7."""
    raw = tomllib.loads(config.read_text())
    env, grammar = raw["task"]["env"], raw["grammar"]["path"]
    kind = "oblique" if "oblique" in grammar else "orthogonal"
    tests = [float(r["test_mean"]) for r in rows]
    return {
        "config": str(config), "command": command(), "env": env, "grammar": grammar,
        "population": raw["ge"].get("n_p"), "generations": raw["run"].get("generations"),
        "runs": rows,
        "test_mean_over_seeds": statistics.fmean(tests),
        "test_std_over_seeds": statistics.pstdev(tests),
        "std_note": "test_std_over_seeds is over the seeds' test means; each run's test_std "
                    "is over its own 100 test episodes",
        "runs_solved": sum(bool(r["solved"]) for r in rows),
        "median_seconds": statistics.median(float(r["seconds"]) for r in rows),
        "table_3_7": TABLE_3_7.get((env, kind)),
        "provenance": provenance(),
    }


def main(argv: list[str] | None = None) -> None:
    """Run the seeds, print the comparison, save the summary."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", type=Path)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--workers", type=int, default=None)
    add_write_flag(parser)
    args = parser.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in args.seeds:
            rows.append(run_seed(args.config, seed, args.workers, Path(tmp) / f"s{seed}"))
            print(json.dumps(rows[-1]), flush=True)
    summary = {**summarise(args.config, rows), "config_text": args.config.read_text()}
    save(results_name(args.config), summary, args.write)
    print(f"{summary['env']} {summary['grammar']}: test {summary['test_mean_over_seeds']:.2f}"
          f" ± {summary['test_std_over_seeds']:.2f} over {len(rows)} seeds, "
          f"{summary['runs_solved']}/{len(rows)} solved, median {summary['median_seconds']} s")
    reference = summary["table_3_7"]
    if reference:
        print(f"Table 3.7 (10 runs, full scale): test {reference[2]} ± {reference[3]}, "
              f"solved {reference[4]}")


if __name__ == "__main__":
    main()
