"""The quick Battlefield run as a user runs it, per seed, and a random team on the same seeds.

For each run seed (``--seeds``, default 0 1 2): ``dtcc evolve examples/quick/battlefield.toml
--seed S`` (the config's 2 workers), then ``dtcc test --json --seed 0`` on its
best.team.json: every team is tested on the same 100 episodes, and so is a random blue team
(``--baseline random``, once). Per seed: the kills margin over the random team in standard
errors of the difference. The figures go to benchmarks/results/marl_quick.json (scratch
copy unless --write). ``--generations N`` runs the same config for N generations instead
(how the quick scale responds to a longer search) and writes marl_quick_gN.json.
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
from typing import Any

from results_io import ROOT, add_write_flag, dtcc_evolve, save


def _test(team: Path, *extra: str) -> dict[str, float]:
    command = [sys.executable, "-c", "from dtcc.cli import main; raise SystemExit(main())",
               "test", str(team), "--json", *extra]
    done = subprocess.run(command, capture_output=True, text=True, check=True)
    return dict(json.loads(done.stdout))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--config", default="examples/quick/battlefield.toml")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--generations", type=int, default=None,
                        help="override the config's [run] generations")
    add_write_flag(parser)
    args = parser.parse_args()
    longer = () if args.generations is None else ("--generations", str(args.generations))
    runs, random = [], None
    with tempfile.TemporaryDirectory() as tmp:
        for seed in args.seeds:
            out = Path(tmp) / f"run-{seed}"
            runs.append(_run(ROOT / args.config, seed, out, *longer))
            if random is None:
                random = _test(out / "best.team.json", "--seed", "0", "--baseline", "random")
            print(json.dumps({"seed": seed, "kills_mean": runs[-1]["team"]["kills_mean"],
                              "random": random["kills_mean"]}), flush=True)
    assert random is not None
    for run in runs:
        run["kills_margin_se"] = _margin(run["team"], random)
    data = {"config": args.config, "config_text": (ROOT / args.config).read_text(),
            "seeds": args.seeds, "generations": args.generations,
            "test_seed": 0, "random": random,
            "kills_mean_per_seed": [r["team"]["kills_mean"] for r in runs],
            "kills_margin_se_per_seed": [round(r["kills_margin_se"], 2) for r in runs],
            "runs": runs}
    name = "marl_quick.json" if args.generations is None else \
        f"marl_quick_g{args.generations}.json"
    save(name, data, args.write)


def _run(config: Path, seed: int, out: Path, *options: str) -> dict[str, Any]:
    """One evolve (``options`` passed on) + test of the quick config with this run seed."""
    seconds = dtcc_evolve(config, seed, out, *options)
    team = out / "best.team.json"
    doc = json.loads(team.read_text())
    start = time.perf_counter()
    tested = _test(team, "--seed", "0")
    test_seconds = time.perf_counter() - start
    log = (out / "log.csv").read_text().splitlines()
    return {"seed": seed, "evolve_seconds": round(seconds, 1),
            "test_seconds": round(test_seconds, 1), "generations_logged": len(log) - 1,
            "log": log, "team": tested, "in_run_test": doc["metrics"],
            "roles": [_role(a) for a in doc["agents"]]}


def _margin(team: dict[str, float], random: dict[str, float]) -> float:
    """(team − random) kills over the standard error of that difference of two means."""
    n = team["episodes"]
    error = math.sqrt((team["kills_std"] ** 2 + random["kills_std"] ** 2) / n)
    difference = team["kills_mean"] - random["kills_mean"]
    return difference / error if error > 0 else (0.0 if difference == 0 else math.inf)


def _role(agent: dict[str, object]) -> dict[str, object]:
    metrics = agent.get("metrics")
    return {"name": agent["name"], "metrics": metrics}


if __name__ == "__main__":
    main()
