"""The quick Battlefield run as a user runs it, and a random blue team on the same seeds.

``dtcc evolve examples/quick/battlefield.toml`` (the config's 2 workers), then
``dtcc test --json`` on its best.team.json and ``dtcc test --baseline random --json`` on
the same 100 seeds; the figures go to benchmarks/results/marl_quick.json (scratch copy
unless --write).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from results_io import ROOT, add_write_flag, dtcc_evolve, save


def _test(team: Path, *extra: str) -> dict[str, float]:
    command = [sys.executable, "-c", "from dtcc.cli import main; raise SystemExit(main())",
               "test", str(team), "--json", *extra]
    done = subprocess.run(command, capture_output=True, text=True, check=True)
    return dict(json.loads(done.stdout))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--config", default="examples/quick/battlefield.toml")
    parser.add_argument("--seed", type=int, default=0)
    add_write_flag(parser)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        seconds = dtcc_evolve(ROOT / args.config, args.seed, out)
        team = out / "best.team.json"
        doc = json.loads(team.read_text())
        start = time.perf_counter()
        tested = _test(team, "--seed", "0")
        test_seconds = time.perf_counter() - start
        random = _test(team, "--seed", "0", "--baseline", "random")
        log = (out / "log.csv").read_text().splitlines()
    data = {"config": args.config, "seed": args.seed, "evolve_seconds": round(seconds, 1),
            "test_seconds": round(test_seconds, 1), "generations_logged": len(log) - 1,
            "log": log, "team": tested, "random": random,
            "in_run_test": doc["metrics"], "roles": [_role(a) for a in doc["agents"]]}
    save("marl_quick.json", data, args.write)
    print(json.dumps({"team": tested["kills_mean"], "random": random["kills_mean"]}))


def _role(agent: dict[str, object]) -> dict[str, object]:
    metrics = agent.get("metrics")
    return {"name": agent["name"], "metrics": metrics}


if __name__ == "__main__":
    main()
