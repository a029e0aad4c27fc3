"""The thesis' tables at full scale: Table 3.7 (CartPole, MountainCar; orthogonal and oblique)
and Table 4.3 (MountainCarContinuous co-evolution), 10 seeds each, native backend.

    python benchmarks/full_scale.py --jobs 2 --write
    python benchmarks/full_scale.py --configs examples/mountaincar_orthogonal.toml --seeds 0 1

Each seed is one complete ``dtcc evolve CONFIG --seed S --out DIR --quiet`` (search with the
config's thesis settings, 100-episode greedy test on unseen seeds, simplification, outputs)
in ``runs/full_scale/<config>/s<seed>``; a finished seed is read, not rerun, and an
interrupted one resumes from its checkpoint, so a stopped table continues where it was. ``--jobs``
runs that many seeds at once (one worker each). Per config, the summary (every seed's row,
mean ± std over seeds, solved share, M, wall time per run) is written as
``full_<config>.json`` under ``runs/benchmarks/results/`` (``benchmarks/results/`` with
``--write``), with the thesis' figures beside it.
"""

from __future__ import annotations

import argparse
import statistics
import tomllib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from continuous_runs import TABLE_4_3
from quick_runs import TABLE_3_7
from results_io import add_write_flag, command, dtcc_evolve, provenance, read_run, save

CONFIGS = [Path("examples/cartpole_orthogonal.toml"), Path("examples/cartpole_oblique.toml"),
           Path("examples/mountaincar_continuous.toml"),
           Path("examples/mountaincar_orthogonal.toml"),
           Path("examples/mountaincar_oblique.toml")]
ROOT = Path("runs/full_scale")


def run_seed(config: Path, seed: int) -> dict[str, Any]:
    """One finished run of ``config`` with ``seed`` (run now, or read if already done).

    ``seconds`` is the wall time of the ``dtcc evolve`` that finished it; for a run read
    back from an earlier invocation it is the search time its log records.
    """
    out = ROOT / config.stem / f"s{seed}"
    generations = tomllib.loads(config.read_text())["run"]["generations"]
    seconds, kind = None, "wall"
    if not ((out / "best.policy.json").is_file() and
            read_run(out)["generations_logged"] == generations + 1):
        resume = ["--resume"] if (out / "checkpoint.json").is_file() else []
        seconds = round(dtcc_evolve(config, seed, out, "--workers", "1", *resume), 1)
    row = read_run(out)
    if seconds is None:
        seconds, kind = row["search_seconds"], "search (read back)"
    return {"seed": seed, "seconds": seconds, "seconds_kind": kind, **row}


def _stats(rows: list[dict[str, Any]], key: str) -> tuple[float, float]:
    values = [float(r[key]) for r in rows]
    return statistics.fmean(values), statistics.pstdev(values)


def summarise(config: Path, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean ± std over seeds (population std of the seeds' figures) beside the thesis."""
    raw = tomllib.loads(config.read_text())
    env, grammar = raw["task"]["env"], raw["grammar"]["path"]
    kind = "oblique" if "oblique" in grammar else "orthogonal"
    return {
        "config": str(config), "command": command(), "env": env, "grammar": grammar,
        "population": raw["ge"].get("n_p"), "generations": raw["run"].get("generations"),
        "runs": rows,
        "train_mean_over_seeds": _stats(rows, "train_mean"),
        "test_mean_over_seeds": _stats(rows, "test_mean"),
        "M_over_seeds": _stats(rows, "M"), "M_simplified_over_seeds": _stats(rows, "M_simplified"),
        "seconds_per_run": _stats(rows, "seconds"),
        "runs_solved": sum(bool(r["solved"]) for r in rows), "n_runs": len(rows),
        "thesis": TABLE_3_7.get((env, kind)) or TABLE_4_3.get(env),
        "std_note": "over seeds: the population std of the seeds' figures; each run's "
                    "test_std is over its own 100 test episodes",
        "provenance": provenance(),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", type=Path, nargs="+", default=CONFIGS)
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    parser.add_argument("--jobs", type=int, default=1, help="seeds run at once")
    add_write_flag(parser)
    args = parser.parse_args()
    for config in args.configs:  # one table at a time, each saved as soon as it is complete
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            rows = list(pool.map(run_seed, [config] * len(args.seeds), args.seeds))
        summary = summarise(config, rows)
        save(f"full_{config.stem}.json", summary, args.write)
        test = summary["test_mean_over_seeds"]
        print(f"{summary['env']} {summary['grammar']}: test {test[0]:.2f} ± {test[1]:.2f}, "
              f"{summary['runs_solved']}/{len(rows)} solved, "
              f"{summary['seconds_per_run'][0]:.0f} s per run; thesis {summary['thesis']}")


if __name__ == "__main__":
    main()
