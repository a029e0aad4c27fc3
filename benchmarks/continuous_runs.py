"""Co-evolution runs (thesis chapter 4) over seeds, next to Table 4.3.

    python benchmarks/continuous_runs.py examples/quick/mountaincar_continuous.toml --seeds 0 1 2
    python benchmarks/continuous_runs.py examples/quick/lunarlander_continuous.toml --seeds 0
    python benchmarks/continuous_runs.py examples/quick/lunarlander_continuous.toml --seeds 0 \
        --generations 90 --resume          # continue that run further


Each seed is a complete ``dtcc evolve`` (co-evolution, 100-episode greedy test,
simplification, Python/C/Markdown outputs) through the Python API, in ``--out-root`` (kept,
so the policies and ``actions.png`` can be read afterwards). The script prints one row per
seed and the mean ± std over seeds next to the thesis' figures, and merges the summary into
``benchmarks/results/continuous.json`` under the task id, so runs of the two tasks made at
different times end up in one file.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from dtcc.config import load
from dtcc.evolve import evolve
from dtcc.finish import finish
from dtcc.workspace import RunDir, grammar_for, task_for

# Table 4.3 (10 runs, full scale): score mean, std, best, worst; M mean, std, best, worst.
TABLE_4_3 = {
    "MountainCarContinuous-v0": {"score": (98.12, 0.78, 98.77, 96.41),
                                 "M": (39.16, 16.36, 17.8, 71.2)},
    "LunarLanderContinuous-v3": {"score": (239.34, 6.40, 252.54, 231.21),
                                 "M": (154.55, 63.78, 63.2, 252.2)},
}
RESULTS = Path(__file__).parent / "results" / "continuous.json"


def run_seed(config_path: Path, seed: int, out_root: Path, workers: int | None,
             generations: int | None, resume: bool = False) -> dict[str, Any]:
    """One complete run (or the continuation of one); its figures as a JSON row.

    ``search_seconds`` is the log's cumulative search time, over every resumed part.
    """
    config = load(config_path)
    run = replace(config.run, seed=seed, out=str(out_root / f"{config_path.stem}-s{seed}"),
                  workers=workers or config.run.workers,
                  generations=config.run.generations if generations is None else generations)
    config = replace(config, run=run)
    task = task_for(config)
    grammar = grammar_for(config, task)
    start = time.perf_counter()
    outcome = evolve(config, RunDir(run.out), resume=resume)
    assert outcome.best is not None and outcome.rows
    done = finish(config, RunDir(run.out), task, grammar, outcome.best, outcome.rows)
    seconds = time.perf_counter() - start
    m, after = done.policy.metrics, done.simplified.after
    return {"seed": seed, "run_dir": run.out, "seconds": round(seconds, 1),
            "search_seconds": round(outcome.rows[-1].seconds, 1),
            "generations": run.generations,
            "env_steps": sum(r.env_steps for r in outcome.rows),
            "train_mean": m["train_mean"], "test_mean": m["test_mean"],
            "test_std": m["test_std"], "solved": m["solved"], "solved_share": m["solved_share"],
            "M": m["complexity_M"], "M_simplified": after.complexity_M,
            "splits_simplified": after.splits, "simplified_test_mean": after.test_mean,
            "actions": [list(row) for row in outcome.best.actions],
            "outputs": sorted(p.name for p in done.outputs)}


def summarise(config_path: Path, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean ± std over seeds of the test score, M and wall time, with Table 4.3 beside."""
    config = load(config_path)

    def stats(key: str) -> tuple[float, float]:
        values = [float(r[key]) for r in rows]
        return statistics.fmean(values), statistics.pstdev(values)

    return {
        "config": str(config_path), "env": config.task.env, "grammar": config.grammar.path,
        "population": config.ge.n_p, "coevo": None if config.coevo is None else {
            "population": config.coevo.population, "selection": config.coevo.selection,
            "n_actions": config.coevo.n_actions, "n_pairs": config.coevo.n_pairs},
        "runs": rows,
        "test_mean_over_seeds": stats("test_mean"), "M_over_seeds": stats("M"),
        "M_simplified_over_seeds": stats("M_simplified"),
        "search_seconds_over_seeds": stats("search_seconds"),
        "runs_solved": sum(bool(r["solved"]) for r in rows),
        "table_4_3": TABLE_4_3.get(config.task.env),
    }


def main() -> None:
    """Run the seeds, print the comparison, merge the summary into the results file."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("config", type=Path)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--generations", type=int, default=None)
    parser.add_argument("--out-root", type=Path, default=Path("runs/benchmarks"))
    parser.add_argument("--resume", action="store_true", help="continue runs in --out-root")
    args = parser.parse_args()
    rows = []
    for seed in args.seeds:
        rows.append(run_seed(args.config, seed, args.out_root, args.workers, args.generations,
                             args.resume))
        print(json.dumps({k: v for k, v in rows[-1].items() if k != "actions"}))
    summary = summarise(args.config, rows)
    results = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    results[summary["env"]] = summary
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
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
