"""Refactor identity: the same seed gives the same policy before and after the run-kind refactor.

The refactor (commits after 5c58575) moved every run kind into ``dtcc/kinds/<kind>/`` behind
one registry and one evolve driver. This script runs ``dtcc evolve`` from an OLD checkout
(e.g. a worktree of 5c58575) and from the NEW one on the same config and seed, one process
at a time with ``--workers 1``, and checks for each config that

* the best policy (``best.policy.json``, or ``best.team.json`` for a team) is identical:
  tree, leaves, metrics and provenance, after dropping what may legitimately differ
  (wall-clock timings, paths, the command line, ``dtcc_version``; see ``VOLATILE``);
* ``checkpoint.json``'s ``state`` is identical;
* the log rows (``log.csv``) are identical without the ``seconds`` column.

Each side uses its own examples file (the tabular examples moved ``generations`` from
``[search]`` to ``[run]``), with the budget given on the command line. Vision counts
generations differently: OLD ``--generations G`` ran G generations in total, NEW runs G after
the initial population, so OLD ``--generations G+1`` is compared with NEW ``--generations G``;
the script also records that the quick vision TOMLs' ``[run] generations`` went down by one.

    python benchmarks/refactor_identity.py --old-root /tmp/dtcc_old --new-root /work/main

writes ``benchmarks/results/refactor_identity.json`` (under --new-root unless --results).
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import time
import tomllib
from pathlib import Path

from results_io import add_write_flag, read_results, save

NAME = "refactor_identity.json"

# (name, config relative to the root, OLD --generations, NEW --generations)
CONFIGS = [
    ("cartpole", "examples/quick/cartpole.toml", None, None),
    ("mountaincar", "examples/quick/mountaincar.toml", None, None),
    ("mountaincar_continuous", "examples/quick/mountaincar_continuous.toml", None, None),
    ("tabular_iris", "examples/tabular_iris.toml", 10, 10),
    ("lunarlander", "examples/quick/lunarlander.toml", 2, 2),
    ("lunarlander_continuous", "examples/quick/lunarlander_continuous.toml", 2, 2),
    ("battlefield", "examples/quick/battlefield.toml", 1, 1),
    ("pong", "examples/quick/pong.toml", 3, 2),
    ("bowling", "examples/quick/bowling.toml", 3, 2),
    ("boxing", "examples/quick/boxing.toml", 3, 2),
]

# Keys dropped before comparing a policy: wall-clock timings, paths, command lines, version.
VOLATILE = {"seconds", "elapsed", "wall_seconds", "time", "timestamp", "created", "date",
            "command", "dtcc_version", "out", "run_dir", "path", "python", "platform",
            "host", "hostname"}


def volatile(key: str) -> bool:
    return key in VOLATILE or key.endswith("_seconds") or key.endswith("_time")


def strip(value):
    """``value`` without volatile keys, recursively."""
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if not volatile(k)}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value


def dropped_paths(value, where: str = "$") -> list[str]:
    """The JSON paths ``strip`` drops from ``value`` (list items: the first three)."""
    out: list[str] = []
    if isinstance(value, dict):
        for k, v in value.items():
            out += [f"{where}.{k}"] if volatile(k) else dropped_paths(v, f"{where}.{k}")
    elif isinstance(value, list):
        for i, v in enumerate(value[:3]):
            out += dropped_paths(v, f"{where}[{i}]")
    return out


def first_difference(a, b, where: str = "$") -> str | None:
    """The JSON path of the first place ``a`` and ``b`` differ (None if equal)."""
    if type(a) is not type(b):
        return f"{where}: type {type(a).__name__} vs {type(b).__name__}"
    if isinstance(a, dict):
        for k in list(a) + [k for k in b if k not in a]:
            if k not in a or k not in b:
                return f"{where}.{k}: only in {'old' if k in a else 'new'}"
            d = first_difference(a[k], b[k], f"{where}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list):
        for i, (x, y) in enumerate(zip(a, b, strict=False)):
            d = first_difference(x, y, f"{where}[{i}]")
            if d:
                return d
        if len(a) != len(b):
            return f"{where}: length {len(a)} vs {len(b)}"
        return None
    if a != b:
        return f"{where}: {json.dumps(a)[:120]} vs {json.dumps(b)[:120]}"
    return None


def log_rows(run_dir: Path) -> list[dict]:
    path = run_dir / "log.csv"
    if not path.exists():
        return []
    with path.open(newline="") as f:
        return [{k: v for k, v in row.items() if k != "seconds"} for row in csv.DictReader(f)]


def policy_file(run_dir: Path) -> Path | None:
    for name in ("best.policy.json", "best.team.json"):
        if (run_dir / name).exists():
            return run_dir / name
    return None


def run(root: Path, config: str, generations: int | None, out: Path) -> dict:
    cmd = [sys.executable, "-m", "dtcc.cli", "evolve", config, "--out", str(out),
           "--workers", "1", "--quiet", "--force"]
    if generations is not None:
        cmd += ["--generations", str(generations)]
    env = dict(os.environ, PYTHONPATH=str(root))
    start = time.monotonic()
    proc = subprocess.run(cmd, cwd=root, env=env, capture_output=True, text=True)
    seconds = time.monotonic() - start
    shown = f"cd {root} && PYTHONPATH={root} " + " ".join(
        ["python"] + cmd[1:])
    return {"command": shown, "returncode": proc.returncode, "wall_seconds": round(seconds, 2),
            "stderr_tail": proc.stderr[-2000:] if proc.returncode else ""}


def compare(old_dir: Path, new_dir: Path) -> dict:
    result: dict = {}
    po, pn = policy_file(old_dir), policy_file(new_dir)
    result["policy_file"] = [po.name if po else None, pn.name if pn else None]
    if po and pn:
        a, b = json.loads(po.read_text()), json.loads(pn.read_text())
        result["policy_dropped_keys"] = sorted(set(dropped_paths(a)) | set(dropped_paths(b)))
        d = first_difference(strip(a), strip(b))
        result["policy_identical"], result["policy_first_difference"] = d is None, d
    else:
        result["policy_identical"], result["policy_first_difference"] = False, "missing"
    co, cn = old_dir / "checkpoint.json", new_dir / "checkpoint.json"
    if co.exists() and cn.exists():
        so, sn = json.loads(co.read_text())["state"], json.loads(cn.read_text())["state"]
        d = first_difference(so, sn, "$.state")
        result["state_identical"], result["state_first_difference"] = d is None, d
    else:
        result["state_identical"], result["state_first_difference"] = False, "missing"
    lo, ln = log_rows(old_dir), log_rows(new_dir)
    d = first_difference(lo, ln, "$.log")
    result["log_rows"] = [len(lo), len(ln)]
    result["log_identical"], result["log_first_difference"] = (d is None and bool(lo)), d
    return result


def vision_generations(old_root: Path, new_root: Path) -> dict:
    """Each quick vision TOML's ``[run] generations``, old and new."""
    out = {}
    for game in ("pong", "bowling", "boxing"):
        rel = f"examples/quick/{game}.toml"
        o = tomllib.loads((old_root / rel).read_text())["run"]["generations"]
        n = tomllib.loads((new_root / rel).read_text())["run"]["generations"]
        out[game] = {"old": o, "new": n, "new_is_old_minus_one": n == o - 1}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old-root", type=Path, required=True)
    ap.add_argument("--new-root", type=Path, required=True)
    ap.add_argument("--work", type=Path, default=Path("/tmp/identity"))
    ap.add_argument("--only", nargs="*", help="config names to run (default: all)")
    ap.add_argument("--compare-only", action="store_true",
                    help="compare existing run dirs under --work without running")
    ap.add_argument("--sides", nargs="+", choices=("old", "new"), default=["old", "new"],
                    help="which sides to run (a side not run keeps its earlier output dir)")
    ap.add_argument("--new-dir-name", default="new",
                    help="NEW side's run dirs are WORK/NAME/<config> (default: new)")
    add_write_flag(ap)
    args = ap.parse_args()
    old_root, new_root = args.old_root.resolve(), args.new_root.resolve()
    report = read_results(NAME, args.write)
    report.setdefault("configs", {})
    report["old_root"], report["new_root"] = str(old_root), str(new_root)
    for root, side in ((old_root, "old"), (new_root, "new")):
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"],
                             capture_output=True, text=True).stdout.strip()
        report[f"{side}_commit"] = rev
    report["vision_toml_generations"] = vision_generations(old_root, new_root)
    for name, config, g_old, g_new in CONFIGS:
        if args.only and name not in args.only:
            continue
        old_dir, new_dir = args.work / "old" / name, args.work / args.new_dir_name / name
        entry = dict(report["configs"].get(name, {}))
        if not args.compare_only:
            if "old" in args.sides:
                entry["old"] = run(old_root, config, g_old, old_dir)
            if "new" in args.sides:
                entry["new"] = run(new_root, config, g_new, new_dir)
        entry["config"] = config
        entry["generations_arg"] = {"old": g_old, "new": g_new}
        entry.update(compare(old_dir, new_dir))
        entry["identical"] = bool(entry["policy_identical"] and entry["state_identical"]
                                  and entry["log_identical"])
        report["configs"][name] = entry
        print(name, "identical" if entry["identical"] else "DIFFERENT",
              {k: entry[k] for k in ("policy_first_difference", "state_first_difference",
                                     "log_first_difference")},
              entry.get("old", {}).get("wall_seconds"), entry.get("new", {}).get("wall_seconds"),
              flush=True)
    report.pop("command", None)
    report.pop("provenance", None)
    save(NAME, report, args.write)


if __name__ == "__main__":
    main()
