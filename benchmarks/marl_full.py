"""Chapter 6 at full scale: Table 6.3 runs of the co-evolution (Table 6.5) and of the
single-policy baseline (Table 6.6), per seed, resumable.

    python benchmarks/marl_full.py --seeds 0 --write
    python benchmarks/marl_full.py --configs examples/battlefield_single.toml --seeds 0 1

Each seed is one complete ``dtcc evolve CONFIG --seed S --out DIR --quiet --workers 1`` (40
generations of 60 teams × 400 episodes of 500 cycles, native engine, then the run's own
100-episode test on unseen seeds) in ``runs/marl_full/<config>/s<seed>``, followed by
``dtcc simplify`` of its best team (M of the simplified trees). A finished seed is read,
not rerun; an interrupted one resumes from its checkpoint. Per config, every seed's row
(kills mean/std/best/worst, agents' returns, completed share, M, wall time) goes to
``marl_full_<config>.json`` beside the thesis' rows of the same table.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
from results_io import ROOT, add_write_flag, dtcc_evolve, read_results, save

from dtcc.kinds.team.backend import factory
from dtcc.kinds.team.evaluate import TeamJob
from dtcc.kinds.team.iql import IQLParams

CONFIGS = [Path("examples/battlefield.toml"), Path("examples/battlefield_single.toml")]
RUNS = ROOT / "runs" / "marl_full"

# Team kills mean per run (10 runs, 100 unseen episodes each) and the completed share, as
# printed in the thesis' Tables 6.5 (co-evolution) and 6.6 (one shared tree).
THESIS = {
    "coevolution": {"table": "6.5",
                    "kills_mean": [11.96, 11.85, 11.98, 11.97, 11.81, 11.91, 8.98, 11.65,
                                   11.15, 11.9],
                    "completed": [0.96, 0.94, 0.98, 0.98, 0.91, 0.97, 0.01, 0.79, 0.63, 0.93]},
    "single": {"table": "6.6",
               "kills_mean": [0.51, 1.87, 11.03, 11.55, 8.08, 9.99, 4.24, 11.16, 0.20, 6.8],
               "completed": [0.0, 0.0, 0.45, 0.87, 0.14, 0.41, 0.0, 0.81, 0.0, 0.03]},
}


def _dtcc(*args: str) -> None:
    command = [sys.executable, "-c", "from dtcc.cli import main; raise SystemExit(main())",
               *args]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"dtcc {' '.join(args)} exited {done.returncode}:\n"
                         f"{done.stderr[-2000:]}")


def _finished(out: Path, generations: int) -> bool:
    log = out / "log.csv"
    return (out / "best.team.json").is_file() and log.is_file() and \
        len(log.read_text().splitlines()) == generations + 2


def run_seed(config: Path, seed: int) -> dict[str, Any]:
    """One finished run of ``config`` with ``seed`` (run or resumed now, or read back)."""
    out = RUNS / config.stem / f"s{seed}"
    generations = int(tomllib.loads(config.read_text())["run"]["generations"])
    seconds: float | None = None
    if not _finished(out, generations):
        resume = ["--resume"] if (out / "checkpoint.json").is_file() else []
        seconds = round(dtcc_evolve(ROOT / config, seed, out, "--workers", "1", *resume), 1)
    simplified = out / "simplified.team.json"
    if not simplified.is_file():
        _dtcc("simplify", str(out / "best.team.json"), "-o", str(simplified), "--seed", "1")
    return _row(out, seed, seconds)


def _row(out: Path, seed: int, seconds: float | None) -> dict[str, Any]:
    best = json.loads((out / "best.team.json").read_text())
    simple = json.loads((out / "simplified.team.json").read_text())
    log = (out / "log.csv").read_text().splitlines()
    search_seconds = float(log[-1].split(",")[-1])
    ms = [float(a["metrics"]["complexity_M"]) for a in best["agents"]]
    simple_ms = [float(a["metrics"]["complexity_M"]) for a in simple["agents"]]
    return {"seed": seed, "test": best["metrics"], "simplified_test": simple["metrics"],
            "search_seconds": round(search_seconds, 1),
            "wall_seconds": seconds, "generations_logged": len(log) - 1,
            "M_per_agent": ms, "M_mean": statistics.fmean(ms),
            "M_simplified_per_agent": simple_ms, "M_simplified_mean": statistics.fmean(simple_ms),
            "log_last": log[-1], "run_dir": str(out.relative_to(ROOT)),
            "who_fights": who_fights(out, best)}


def who_fights(out: Path, best: dict[str, Any], seeds: tuple[int, ...] = (0, 1)
               ) -> dict[str, Any]:
    """The best team's trees in fresh training evaluations (new leaves, IQL as in the search).

    An agent's fitness in the search was measured beside other teammates; here all twelve
    best trees play together, so this says how many of them fight (fitness > 0: more hit
    and kill reward than step and attack cost) once they are one team.
    """
    raw = tomllib.loads((out / "config.toml").read_text())
    cycles, episodes = int(raw["task"]["max_cycles"]), int(raw["team"]["episodes"])
    texts = tuple(a["phenotype"] for a in best["agents"])
    evaluator = factory(raw["task"]["env"], cycles, IQLParams(**raw.get("iql", {})), "auto")
    try:
        runs = [evaluator(TeamJob(texts, np.random.SeedSequence(s), episodes)) for s in seeds]
    finally:
        evaluator.close()
    return {"seeds": list(seeds), "episodes": episodes,
            "fitness_per_agent": [[round(f, 2) for f in r.fitness] for r in runs],
            "fighters": [sum(f > 0 for f in r.fitness) for r in runs],
            "kills_mean": [round(r.kills_mean, 3) for r in runs],
            "search_fitness_per_agent": [round(float(a["metrics"]["fitness"]), 2)
                                         for a in best["agents"]]}


def summarise(config: Path, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Every seed's row, the mean over seeds of the kills, beside the thesis' table."""
    raw = tomllib.loads(config.read_text())
    mode = raw["team"]["mode"]
    kills = [float(r["test"]["kills_mean"]) for r in rows]
    return {"config": str(config), "mode": mode, "population": raw["ge"]["n_p"],
            "generations": raw["run"]["generations"], "episodes": raw["team"]["episodes"],
            "runs": rows, "kills_mean_per_seed": kills,
            "completed_per_seed": [float(r["test"]["completed_share"]) for r in rows],
            "kills_mean_over_seeds": statistics.fmean(kills) if kills else None,
            "thesis": THESIS[mode]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--configs", type=Path, nargs="+", default=CONFIGS)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    add_write_flag(parser)
    args = parser.parse_args()
    for config in args.configs:
        name = f"marl_full_{config.stem}.json"
        for seed in args.seeds:
            row = run_seed(config, seed)
            print(json.dumps({"config": config.stem, "seed": seed,
                              "kills_mean": row["test"]["kills_mean"]}), flush=True)
            # Read just before writing: another invocation may have added seeds meanwhile.
            known = {int(r["seed"]): r for r in read_results(name, args.write).get("runs", [])}
            if row["wall_seconds"] is None and seed in known:  # read back: keep its time
                row["wall_seconds"] = known[seed].get("wall_seconds")
            known[seed] = row
            save(name, summarise(config, [known[s] for s in sorted(known)]), args.write)


if __name__ == "__main__":
    main()
