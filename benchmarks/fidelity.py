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

Runs go seed by seed (every task and setting for seed 0, then seed 1, …) and the results
file is rewritten after each one, so an interrupted benchmark still holds balanced, complete
rows; ``--reuse`` takes a run whose directory already holds its ``fidelity.run.json``
(figures and wall time, written when it finished) instead of running it again.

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
        def swap(match: re.Match[str], key: str = key, value: str = value) -> str:
            return f"{key} = {value}{match.group(1) or ''}"

        text, hits = re.subn(rf"(?m)^{key} = [^#\n]*?(\s*#.*)?$", swap, text)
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


def run_one(task: str, setting: str, seed: int, reuse: bool) -> dict[str, Any]:
    """Evolve one (task, setting, seed) and read its best policy's metrics."""
    base = WORK / task / setting
    sidecar = base / f"seed{seed}" / "fidelity.run.json"
    if reuse and sidecar.exists():
        return dict(json.loads(sidecar.read_text()))
    base.mkdir(parents=True, exist_ok=True)
    config = TASKS[task]
    if setting == "improved":
        variant = base / f"{config.stem}.improved.toml"
        variant.write_text(improved_toml(config), encoding="utf-8")
        config = variant
    out = base / f"seed{seed}"
    seconds = evolve(config, seed, out)
    metrics = json.loads((out / "best.policy.json").read_text())["metrics"]
    row = {"seed": seed, "test_mean": metrics["test_mean"],
           "solved_share": metrics["solved_share"], "complexity_M": metrics["complexity_M"],
           "train_mean": metrics["train_mean"], "seconds": round(seconds, 1)}
    sidecar.write_text(json.dumps(row) + "\n")
    return row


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
    parser.add_argument("--reuse", action="store_true",
                        help="take finished runs (fidelity.run.json present) as they are")
    add_write_flag(parser)
    args = parser.parse_args(argv)
    if any(seed < 0 for seed in args.seeds):
        parser.error("seeds must be >= 0")
    write = args.write or not (TRACKED / NAME).exists()
    rows: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for seed in args.seeds:
        for task in args.tasks:
            for setting in ("thesis", "improved"):
                rows.setdefault((task, setting), []).append(
                    run_one(task, setting, seed, args.reuse))
                print(f"{task} {setting} seed {seed}: {rows[task, setting][-1]}", flush=True)
                results = {t: {s: {"runs": r, "summary": summary(r)}
                               for (t2, s), r in rows.items() if t2 == t} for t in args.tasks
                           if any(t2 == t for t2, _ in rows)}
                save(NAME, record(argv, args.tasks, results), write)
    print(table(results))


def record(argv: list[str] | None, tasks: list[str], results: dict[str, Any]
           ) -> dict[str, Any]:
    """The results file's content."""
    return {"command": "python benchmarks/fidelity.py " + " ".join(argv or sys.argv[1:]),
            "configs": {t: str(TASKS[t].relative_to(ROOT)) for t in tasks},
            "improved_switches": IMPROVED, "results": results,
            "std_note": "std is the population std over seeds; wall seconds are on 2 shared, "
                        "busy cores", "provenance": provenance()}


if __name__ == "__main__":
    main()
