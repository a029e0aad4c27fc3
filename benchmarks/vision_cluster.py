"""What a whole Table 5.1 run costs on a Dask cluster, from a timed slice of one generation.

    python benchmarks/vision_cluster.py --games pong bowling boxing --slice 10

A Table 5.1 generation pairs 50 kernel sets with 50 trees (2 500 pairs, 3 episodes each, to
the game's own end). That is ~40 minutes a generation on the 2 cores here, so the benchmark
times a fixed slice of it instead: ``dtcc evolve`` of the game's full config
(``examples/<game>.toml``) with the same settings except ``--slice`` kernel sets × trees,
generation 0 only, and DBSCAN skipping off (so every pair is played), on a 2-worker Dask
``LocalCluster`` (``--scheduler local --workers 2``). The search time and frames come from
the run's ``log.csv``; the CPU time is that of the whole command (all its processes).

From the slice's seconds per pair on 2 workers it estimates a whole Table 5.1 run on 10, 70
(the thesis' allocation) and 200 workers: ``generations`` (the config's 100) × ceil(pairs /
W) pair evaluations, with pairs = 2 500 or 2 500 × (1 − 0.41) for the thesis' measured
saving from skipping (thesis 5.3: 41 % ± 12 %). It is a floor, not a forecast: the pipelines
of generation 0 lose fast, and games that are played well last longer (a Pong game won 21–0
is about 10 400 frames; a lost one is nearer 3 500), so later generations cost more per pair.
"""

from __future__ import annotations

import argparse
import csv
import math
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Any

from results_io import ROOT, add_write_flag, children_cpu, dtcc_evolve, save

from dtcc.kinds.vision.config import dump_toml, load_vision_config

WORKERS = 2
TABLE_PAIRS = 50 * 50
THESIS_SAVED = 0.41
ESTIMATE_WORKERS = (10, 70, 200)


def _slice_config(game: str, size: int, folder: Path) -> tuple[Path, int]:
    """The full config with ``size`` × ``size`` pairs, no skipping, a one-episode test."""
    full = load_vision_config(ROOT / "examples" / f"{game}.toml")
    cut = replace(full, vision=replace(full.vision, population=size),
                  tree=replace(full.tree, population=size,
                               tournament=min(size, full.tree.tournament)),
                  clustering=replace(full.clustering, enabled=False),
                  test=replace(full.test, episodes=1, max_steps=100))
    path = folder / f"{game}_slice.toml"
    path.write_text(dump_toml(cut))
    return path, full.run.generations


def time_slice(game: str, size: int, seed: int) -> dict[str, Any]:
    """Generation 0 of the slice on a 2-worker LocalCluster: seconds, pairs, frames."""
    with tempfile.TemporaryDirectory() as tmp:
        config, generations = _slice_config(game, size, Path(tmp))
        cpu = children_cpu()
        wall = dtcc_evolve(config, seed, Path(tmp) / "run", "--generations", "0",
                           "--workers", str(WORKERS), "--scheduler", "local")
        cpu = children_cpu() - cpu
        with (Path(tmp) / "run" / "log.csv").open(newline="") as handle:
            row = list(csv.DictReader(handle))[-1]
    pairs = int(row["evaluations"])
    search = float(row["seconds"])
    frames = int(float(row["env_steps"]))
    per_pair = search / pairs  # wall seconds a pair costs the 2-worker cluster
    return {"game": game, "pairs": pairs, "episodes_per_pair": 3, "frames": frames,
            "frames_per_pair": frames / pairs, "search_seconds": round(search, 1),
            "command_seconds": round(wall, 1), "command_cpu_seconds": round(cpu, 1),
            "seconds_per_pair_on_2_workers": per_pair,
            "generation_minutes_on_2_workers": TABLE_PAIRS * per_pair / 60,
            "estimate_hours": estimate(per_pair * WORKERS, generations),
            "generations": generations}


def estimate(cpu_per_pair: float, generations: int) -> dict[str, dict[str, float]]:
    """Hours of a whole run on W workers, without and with the thesis' skipping."""
    out: dict[str, dict[str, float]] = {}
    for label, pairs in (("no_skipping", TABLE_PAIRS),
                         ("thesis_skipping", round(TABLE_PAIRS * (1 - THESIS_SAVED)))):
        out[label] = {str(w): round(generations * math.ceil(pairs / w) * cpu_per_pair / 3600, 2)
                      for w in ESTIMATE_WORKERS}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--games", nargs="+", default=["pong", "bowling", "boxing"],
                        choices=["pong", "bowling", "boxing"])
    parser.add_argument("--slice", type=int, default=10, help="kernel sets and trees (≥ 3)")
    parser.add_argument("--seed", type=int, default=0)
    add_write_flag(parser)
    args = parser.parse_args()
    if args.slice < 3:
        parser.error("--slice must be at least 3")
    rows = []
    for game in args.games:
        row = time_slice(game, args.slice, args.seed)
        rows.append(row)
        hours = row["estimate_hours"]
        print(f"{game}: {row['pairs']} pairs in {row['search_seconds']} s "
              f"({row['frames_per_pair']:.0f} frames a pair); one Table 5.1 generation "
              f"≈ {row['generation_minutes_on_2_workers']:.0f} min on 2 workers; whole run "
              f"{hours['no_skipping']} h without skipping, {hours['thesis_skipping']} h "
              f"with the thesis' 41 % (workers: hours)")
    save("vision_cluster.json", {"slice": args.slice, "workers": WORKERS, "seed": args.seed,
                                 "thesis_saved_share": THESIS_SAVED, "games": rows},
         args.write)


if __name__ == "__main__":
    main()
