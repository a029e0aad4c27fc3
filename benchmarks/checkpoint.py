"""What a checkpoint costs at the end of a long run against at its start (issue 27, item 4).

    python benchmarks/checkpoint.py --write

Runs ``examples/mountaincar_orthogonal.toml`` (Table 3.7's population of 200 genotypes of
1024 codons) for 2 000 generations with one training episode per evaluation (a checkpoint
holds the same state whatever n_e is, and the run is ten times shorter), keeping the state
and log of its first and last checkpoints. Each checkpoint is then written again, ``--repeats``
times, into a fresh run directory holding the log up to the generation before it, exactly
as the run wrote it, and the medians are compared: last line ``checkpoint_growth=<r>``, the
last checkpoint's cost over the first's (goal ≤ 1.5). The same replay through the previous
checkpoint format (``dtcc.checkpoint/2``: the whole log inside the state file, ``log.csv``
rewritten) is printed beside it.
"""

from __future__ import annotations

import argparse
import csv
import io
import statistics
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from results_io import add_write_flag, save

from dtcc.artifacts import write_json, write_text
from dtcc.config import load
from dtcc.kinds.registry import evolve
from dtcc.run import RunDir

CONFIG = Path("examples/mountaincar_orthogonal.toml")


def record_run(generations: int, out: Path) -> tuple[list[tuple[dict[str, Any], int]],
                                                     list[dict[str, Any]], float]:
    """Run the config; (state, row count) of its first and last checkpoint, its log, seconds."""
    config = load(CONFIG)
    config = replace(config, fitness=replace(config.fitness, episodes=1),
                     run=replace(config.run, generations=generations, out=str(out)))
    kept: list[tuple[dict[str, Any], int]] = []
    log: list[dict[str, Any]] = []
    original = RunDir.save

    def recording(self: RunDir, state: Any, rows: list[dict[str, Any]]) -> None:
        kept[min(len(kept), 1):] = [(dict(state), len(rows))]  # the first and the latest
        log[:] = rows
        original(self, state, rows)

    RunDir.save = recording  # type: ignore[method-assign]
    started = time.perf_counter()
    try:
        evolve(config, RunDir(out))
    finally:
        RunDir.save = original  # type: ignore[method-assign]
    return kept, list(log), time.perf_counter() - started


def _inline(run: RunDir, state: dict[str, Any], rows: list[dict[str, Any]]) -> None:
    """The previous format's checkpoint: the whole log inside, ``log.csv`` rewritten."""
    write_json(run.checkpoint, {"format": "dtcc.checkpoint/2", "kind": "discrete",
                                "config": "", "state": state, "log": rows}, indent=None)
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_text(run.log, out.getvalue())


def replay(state: dict[str, Any], rows: list[dict[str, Any]], inline: bool) -> float:
    """Seconds one checkpoint of ``rows`` takes in a directory holding all rows but the last."""
    with tempfile.TemporaryDirectory() as tmp:
        run = RunDir(tmp)
        run.open("discrete", "", "", resume=False)
        if inline:
            started = time.perf_counter()
            _inline(run, state, rows)
        else:
            if len(rows) > 1:
                run.save(state, rows[:-1])
            started = time.perf_counter()
            run.save(state, rows)
        seconds = time.perf_counter() - started
        run.close()
    return seconds


def median_costs(first: tuple[dict[str, Any], list[dict[str, Any]]],
                 last: tuple[dict[str, Any], list[dict[str, Any]]], inline: bool,
                 repeats: int) -> dict[str, float]:
    """Median seconds of ``repeats`` replays of each, interleaved (the machine's speed
    drifts while other jobs share it, and both see the same drift)."""
    times: dict[str, list[float]] = {"first": [], "last": []}
    for _ in range(repeats):
        times["first"].append(replay(*first, inline))
        times["last"].append(replay(*last, inline))
    costs = {name: statistics.median(values) for name, values in times.items()}
    return {**costs, "growth": costs["last"] / costs["first"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=21)
    add_write_flag(parser)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        kept, log, seconds = record_run(args.generations, Path(tmp) / "run")
    (first, n_first), (last, n_last) = kept[0], kept[-1]
    costs = {name: median_costs((first, log[:n_first]), (last, log[:n_last]), inline,
                                args.repeats)
             for name, inline in (("appended", False), ("inline_log", True))}
    growth = costs["appended"]["growth"]
    for name, cost in costs.items():
        print(f"{name}: first checkpoint ({n_first} row) {cost['first'] * 1e3:.2f} ms, "
              f"last ({n_last} rows) {cost['last'] * 1e3:.2f} ms, ×{cost['growth']:.2f}")
    save("checkpoint.json", {"config": str(CONFIG), "generations": args.generations,
                             "episodes": 1, "run_seconds": round(seconds, 1),
                             "rows": [n_first, n_last], "repeats": args.repeats,
                             "median_seconds": costs, "checkpoint_growth": growth},
         args.write)
    print(f"checkpoint_growth={growth:.2f}")


if __name__ == "__main__":
    main()
