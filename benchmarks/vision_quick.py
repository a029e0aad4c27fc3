"""The quick vision configs end to end: evolve, test the pipeline, test random actions.

    python benchmarks/vision_quick.py
    python benchmarks/vision_quick.py --games boxing --seeds 0 1 2 --episodes 100

For each of examples/quick/{pong,bowling,boxing}.toml and each ``--seeds`` run seed:
``dtcc evolve`` (the config's workers, its wall time), then ``dtcc test --json`` of the best
pipeline and ``dtcc test --json --baseline random`` on the same test episodes, each
``--episodes`` episodes capped at the game's ``--max-steps`` below (a pipeline that never
throws would play Bowling's 108 000 frames), and the pipeline's margin over random actions
in standard errors of the difference. Writes ``vision_quick.json`` (``--write``: the tracked
copy); a game run for several seeds lists each seed's figures under ``seeds``.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from results_io import (
    ROOT,
    add_write_flag,
    command,
    dtcc_evolve,
    provenance,
    read_results,
    save,
)

GAMES = {"pong": 20000, "bowling": 10000, "boxing": 10000}


def _test(policy: Path, episodes: int, cap: int, *extra: str) -> dict[str, object]:
    command = [sys.executable, "-c", "from dtcc.cli import main; raise SystemExit(main())",
               "test", str(policy), "--json", "--episodes", str(episodes), "--max-steps",
               str(cap), *extra]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(done.stderr[-2000:])
    return dict(json.loads(done.stdout))


def run(game: str, episodes: int, out_root: Path, seed: int = 0) -> dict[str, object]:
    config = ROOT / "examples" / "quick" / f"{game}.toml"
    out = out_root / game / f"s{seed}"
    seconds = dtcc_evolve(config, seed, out)
    log = (out / "log.csv").read_text().splitlines()
    header = log[0].split(",")
    rows = [dict(zip(header, line.split(","), strict=True)) for line in log[1:]]
    policy = out / "best.policy.json"
    metrics = json.loads(policy.read_text())["metrics"]
    start = time.perf_counter()
    pipeline = _test(policy, episodes, GAMES[game])
    test_seconds = time.perf_counter() - start
    baseline = _test(policy, episodes, GAMES[game], "--baseline", "random")
    pairs = sum(int(r["pairs"]) for r in rows)
    evaluated = sum(int(r["evaluations"]) for r in rows)
    return {"config": str(config.relative_to(ROOT)), "config_text": config.read_text(),
            "seed": seed,
            "evolve_seconds": round(seconds, 1),
            "generations": len(rows), "train_best": metrics["train_mean"],
            "best_generation": _first_at_best(rows),
            "complexity_M": metrics["complexity_M"], "pairs": pairs, "evaluated": evaluated,
            "saved_share": round(1 - evaluated / pairs, 3), "test_max_steps": GAMES[game],
            "pipeline": pipeline, "random": baseline, "test_seconds": round(test_seconds, 1),
            **margin(pipeline, baseline, episodes)}


def _first_at_best(rows: list[dict[str, str]]) -> int:
    """The first generation whose best-ever score is the run's final one."""
    final = float(rows[-1]["best_ever"])
    return next(i for i, r in enumerate(rows) if float(r["best_ever"]) == final)


def margin(pipeline: dict[str, object], baseline: dict[str, object],
           episodes: int) -> dict[str, float | None]:
    """Pipeline minus random actions, and that difference in standard errors of it.

    The two sides are independent samples of ``episodes`` test episodes each (the same seeds,
    but a deterministic NoFrameskip pipeline plays one episode whatever the seed).
    """
    diff = float(pipeline["mean"]) - float(baseline["mean"])  # type: ignore[arg-type]
    se = math.sqrt((float(pipeline["std"]) ** 2  # type: ignore[arg-type]
                    + float(baseline["std"]) ** 2) / episodes)  # type: ignore[arg-type]
    return {"margin": round(diff, 3), "margin_se": round(diff / se, 2) if se > 0 else None}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", default="pong,bowling,boxing")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0],
                        help="run seeds (several: the entry lists every seed's figures)")
    parser.add_argument("--out-root", type=Path, default=None,
                        help="keep the run directories here (default: a temporary folder)")
    add_write_flag(parser)
    args = parser.parse_args()
    # Games not run this time keep their entries (each entry names its own command).
    results: dict[str, object] = dict(read_results("vision_quick.json", args.write)
                                      .get("games", {}))
    with tempfile.TemporaryDirectory() as tmp:
        root = args.out_root or Path(tmp)
        for game in args.games.split(","):
            runs = [run(game, args.episodes, root, seed) for seed in args.seeds]
            entry = runs[0] if len(runs) == 1 else {"seeds": runs}
            results[game] = {**entry, "command": command(), "provenance": provenance()}
            print(json.dumps({game: results[game]}))
    save("vision_quick.json", {"episodes": args.episodes, "games": results}, args.write)


if __name__ == "__main__":
    main()
