"""Co-evolution runs (thesis chapter 4) over seeds, next to Table 4.3.

    python benchmarks/continuous_runs.py      # examples/quick/mountaincar_continuous.toml, 3 seeds
    python benchmarks/continuous_runs.py examples/quick/lunarlander_continuous.toml --seeds 0
    python benchmarks/continuous_runs.py examples/quick/lunarlander_continuous.toml --seeds 0 \
        --generations 90 --resume          # continue that run further


Each seed is a complete ``dtcc evolve CONFIG --seed S --out DIR --quiet`` in a subprocess
(co-evolution, 100-episode greedy test, simplification, Python/C/Markdown outputs), in
``--out-root`` (kept, so the policies and ``actions.png`` can be read afterwards). The
script prints one row per seed and the mean ± std over seeds next to the thesis' figures,
and merges the summary into ``continuous.json`` under the task id, so runs of the two tasks
made at different times end up in one file: ``runs/benchmarks/results/continuous.json``,
or the tracked ``benchmarks/results/continuous.json`` with ``--write``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tomllib
from pathlib import Path
from typing import Any

from results_io import (
    add_write_flag,
    command,
    dtcc_evolve,
    provenance,
    read_results,
    read_run,
    save,
)

# Table 4.3 (10 runs, full scale): score mean, std, best, worst; M mean, std, best, worst.
TABLE_4_3 = {
    "MountainCarContinuous-v0": {"score": (98.12, 0.78, 98.77, 96.41),
                                 "M": (39.16, 16.36, 17.8, 71.2)},
    "LunarLanderContinuous-v3": {"score": (239.34, 6.40, 252.54, 231.21),
                                 "M": (154.55, 63.78, 63.2, 252.2)},
}
DEFAULT_CONFIG = Path("examples/quick/mountaincar_continuous.toml")


def run_seed(config_path: Path, seed: int, out_root: Path, workers: int | None,
             generations: int | None, resume: bool = False) -> dict[str, Any]:
    """One complete run (or the continuation of one); its figures as a JSON row.

    ``search_seconds`` is the log's cumulative search time, over every resumed part.
    """
    out = out_root / f"{config_path.stem}-s{seed}"
    options = [*(["--workers", str(workers)] if workers else []),
               *(["--generations", str(generations)] if generations is not None else []),
               *(["--resume"] if resume else [])]
    seconds = dtcc_evolve(config_path, seed, out, *options)
    row = read_run(out)
    return {"seed": seed, "run_dir": str(out), "seconds": round(seconds, 1),
            "generations": row["generations_logged"], **row}


def summarise(config_path: Path, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean ± std over seeds of the test score, M and wall time, with Table 4.3 beside."""
    config = tomllib.loads(config_path.read_text())
    coevo = config.get("coevo")

    def stats(key: str) -> tuple[float, float]:
        values = [float(r[key]) for r in rows]
        return statistics.fmean(values), statistics.pstdev(values)

    return {
        "config": str(config_path), "command": command(), "env": config["task"]["env"],
        "grammar": config["grammar"]["path"], "population": config["ge"].get("n_p"),
        "coevo": coevo,
        "runs": rows,
        "test_mean_over_seeds": stats("test_mean"), "M_over_seeds": stats("M"),
        "M_simplified_over_seeds": stats("M_simplified"),
        "search_seconds_over_seeds": stats("search_seconds"),
        "runs_solved": sum(bool(r["solved"]) for r in rows),
        "table_4_3": TABLE_4_3.get(config["task"]["env"]),
        "std_note": "over seeds: the std of the seeds' test means (0 for one seed); each "
                    "run's test_std is over its own 100 test episodes",
        "provenance": provenance(),
    }


def main() -> None:
    """Run the seeds, print the comparison, merge the summary into the results file."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("config", type=Path, nargs="?", default=DEFAULT_CONFIG,
                        help=f"a continuous config (default: {DEFAULT_CONFIG})")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--generations", type=int, default=None)
    parser.add_argument("--out-root", type=Path, default=Path("runs/benchmarks"))
    parser.add_argument("--resume", action="store_true", help="continue runs in --out-root")
    add_write_flag(parser)
    args = parser.parse_args()
    rows = []
    for seed in args.seeds:
        rows.append(run_seed(args.config, seed, args.out_root, args.workers, args.generations,
                             args.resume))
        print(json.dumps(rows[-1]), flush=True)
    summary = summarise(args.config, rows)
    results = read_results("continuous.json", args.write)
    results[summary["env"]] = summary  # each task's summary carries its own provenance
    save("continuous.json", results, args.write, stamp=False)
    (mean, std), (m_mean, m_std) = summary["test_mean_over_seeds"], summary["M_over_seeds"]
    sm, ss = summary["M_simplified_over_seeds"]
    print(f"{summary['env']}: test {mean:.2f} ± {std:.2f} over {len(rows)} seeds, "
          f"{summary['runs_solved']}/{len(rows)} solved; M {m_mean:.1f} ± {m_std:.1f} "
          f"(simplified {sm:.1f} ± {ss:.1f}); "
          f"{summary['search_seconds_over_seeds'][0]:.0f} s of search per run")
    reference = summary["table_4_3"]
    if reference:
        print(f"Table 4.3 (10 runs, full scale): score {reference['score'][0]} ± "
              f"{reference['score'][1]}, M {reference['M'][0]} ± {reference['M'][1]}")


if __name__ == "__main__":
    main()
