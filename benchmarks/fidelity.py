"""Thesis settings vs dtcc's improvements: quick configs, several seeds, through the CLI.

    python benchmarks/fidelity.py                       # 3 tasks x 2 settings x seeds 0 1 2
    python benchmarks/fidelity.py --tasks cartpole --seeds 0
    python benchmarks/fidelity.py --write               # replace benchmarks/results/fidelity.json

Every thesis config states the thesis' method explicitly (issue 9, "fidelity switches"):
own-parent replacement, random argmax ties, a bootstrapped terminal step, α = 1/(v + 1)
for the "auto" rate, fitness = mean of all episodes, UMDA_c^G on raw samples. The
"improved" setting is the same TOML with each switch turned to dtcc's variant
(``IMPROVED``), written next to the run directories. Each (task, setting, seed) is one
complete ``dtcc evolve CONFIG --seed S --out DIR --quiet`` in a subprocess, exactly what a
user runs; the figures come from the run's ``best.policy.json`` metrics and the wall time
of the subprocess.

The results go to ``benchmarks/results/fidelity.json``; if that file already exists it is
only replaced with ``--write`` (otherwise the scratch copy under ``runs/benchmarks/results/``
is written), so trying the benchmark never changes a published figure.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from results_io import ROOT, TRACKED, add_write_flag, provenance, save

NAME = "fidelity.json"
TASKS = {
    "cartpole": ROOT / "examples" / "quick" / "cartpole.toml",
    "mountaincar": ROOT / "examples" / "quick" / "mountaincar.toml",
    "mountaincar_continuous": ROOT / "examples" / "quick" / "mountaincar_continuous.toml",
}
IMPROVED = {
    "replacement": '"pairs"',
    "always_bootstrap": "false",
    "ties": '"first"',
    "visit_offset": "0",
    "early_stopping_score": '"window"',
    "clip": "true",
}
"""dtcc's variant of each fidelity switch (the thesis value is in every thesis config)."""
WORK = ROOT / "runs" / "benchmarks" / "fidelity"
RETRIES, RETRY_SECONDS = 4, 150


def improved_toml(config: Path) -> str:
    """The config's text with every fidelity switch set to dtcc's variant.

    Raises:
        SystemExit: A switch the config must state (all but ``clip`` without ``[coevo]``)
            is missing, so the variant would silently equal the thesis run.
    """
    text = config.read_text(encoding="utf-8")
    for key, value in IMPROVED.items():
        text, hits = re.subn(rf"(?m)^{key} = [^#\n]*?(\s*#.*)?$",
                             lambda m, k=key, v=value: f"{k} = {v}{m.group(1) or ''}", text)
        if hits != 1 and not (key == "clip" and "[coevo]" not in text):
            raise SystemExit(f"{config}: expected one '{key} = ...' line, found {hits}")
    return text


def evolve(config: Path, seed: int, out: Path) -> float:
    """One ``dtcc evolve`` as a user runs it; wall seconds. Retries a broken CLI import.

    The CLI is being refactored in the same checkout, so an import error may be transient:
    the run is retried a few times, minutes apart, before giving up.
    """
    command = [sys.executable, "-c", "from dtcc.cli import main; raise SystemExit(main())",
               "evolve", str(config), "--seed", str(seed), "--out", str(out), "--quiet"]
    for attempt in range(RETRIES + 1):
        if out.exists():
            shutil.rmtree(out)
        start = time.perf_counter()
        done = subprocess.run(command, capture_output=True, text=True, cwd=ROOT)
        seconds = time.perf_counter() - start
        if done.returncode == 0:
            return seconds
        transient = "Traceback" in done.stderr or "Error" in done.stderr
        if attempt == RETRIES or not transient:
            break
        print(f"  {config.name} seed {seed}: exit {done.returncode}, retrying in "
              f"{RETRY_SECONDS} s: {done.stderr.strip().splitlines()[-1][:200]}", flush=True)
        time.sleep(RETRY_SECONDS)
    raise SystemExit(f"{config} seed {seed}: dtcc evolve exited {done.returncode}:\n"
                     f"{done.stderr[-2000:]}")


def run_one(task: str, setting: str, seed: int) -> dict[str, Any]:
    """Evolve one (task, setting, seed) and read its best policy's metrics."""
    base = WORK / task / setting
    base.mkdir(parents=True, exist_ok=True)
    config = TASKS[task]
    if setting == "improved":
        variant = base / f"{config.stem}.improved.toml"
        variant.write_text(improved_toml(config), encoding="utf-8")
        config = variant
    out = base / f"seed{seed}"
    seconds = evolve(config, seed, out)
    metrics = json.loads((out / "best.policy.json").read_text())["metrics"]
    return {"seed": seed, "test_mean": metrics["test_mean"],
            "solved_share": metrics["solved_share"], "complexity_M": metrics["complexity_M"],
            "train_mean": metrics["train_mean"], "seconds": round(seconds, 1)}


def summary(rows: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Mean and population std over seeds of each figure."""
    keys = ("test_mean", "solved_share", "complexity_M", "seconds")
    return {k: {"mean": statistics.fmean(float(r[k]) for r in rows),
                "std": statistics.pstdev(float(r[k]) for r in rows)} for k in keys}


def table(results: dict[str, Any]) -> str:
    """The Markdown table of mean ± std over seeds per (task, setting)."""
    lines = ["| task | setting | seeds | test mean | solved share | M | wall s |",
             "|---|---|---|---|---|---|---|"]
    for task, settings in results.items():
        for setting, entry in settings.items():
            s = entry["summary"]
            cells = [f"{s[k]['mean']:.{d}f} ± {s[k]['std']:.{d}f}" for k, d in
                     (("test_mean", 1), ("solved_share", 2), ("complexity_M", 1),
                      ("seconds", 0))]
            seeds = ",".join(str(r["seed"]) for r in entry["runs"])
            lines.append(f"| {task} | {setting} | {seeds} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    """Run every (task, setting, seed), print the table, save the results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--tasks", nargs="+", choices=sorted(TASKS), default=list(TASKS))
    add_write_flag(parser)
    args = parser.parse_args(argv)
    if any(seed < 0 for seed in args.seeds):
        parser.error("seeds must be >= 0")
    results: dict[str, Any] = {}
    for task in args.tasks:
        results[task] = {}
        for setting in ("thesis", "improved"):
            rows = []
            for seed in args.seeds:
                rows.append(run_one(task, setting, seed))
                print(f"{task} {setting} seed {seed}: {rows[-1]}", flush=True)
            results[task][setting] = {"runs": rows, "summary": summary(rows)}
    print(table(results))
    data = {"command": "python benchmarks/fidelity.py " + " ".join(argv or sys.argv[1:]),
            "configs": {t: str(TASKS[t].relative_to(ROOT)) for t in args.tasks},
            "improved_switches": IMPROVED, "results": results,
            "std_note": "std is the population std over seeds", "provenance": provenance()}
    save(NAME, data, args.write or not (TRACKED / NAME).exists())


if __name__ == "__main__":
    main()
