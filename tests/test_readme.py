"""The README's Python example runs as written."""

import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_readme_python_example_runs() -> None:
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README has a Python example"
    for block in blocks:
        done = subprocess.run([sys.executable, "-c", block], cwd=ROOT, capture_output=True,
                              text=True, timeout=60)
        assert done.returncode == 0, done.stderr
        assert "M =" in done.stdout


RESULTS = ROOT / "benchmarks" / "results"
# Results made before benchmarks recorded their command (the README names the command that
# regenerates each): a 35-minute run kept for the record (not in the README). Re-run it
# with --write to stamp it, then remove it from here.
UNSTAMPED = {("continuous.json", "LunarLanderContinuous-v3")}


def _commands(name: str, data: dict[str, object]) -> list[tuple[tuple[str, str], object]]:
    """(file, part) → the command recorded there; merged files keep one part per task."""
    if "command" in data or "runs" in data or name != "continuous.json":
        return [((name, ""), data.get("command"))]
    return [((name, key), part.get("command")) for key, part in data.items()
            if isinstance(part, dict)]


def test_every_results_file_comes_from_a_readme_command() -> None:
    text = " ".join((ROOT / "README.md").read_text().split())
    for path in sorted(RESULTS.glob("*.json")):
        if path.name == "fidelity.json":  # benchmarks/fidelity.py: another section's table
            continue
        for where, command in _commands(path.name, json.loads(path.read_text())):
            if where in UNSTAMPED:
                continue
            assert isinstance(command, str), f"{where}: no command recorded"
            # Where a run keeps its run directories does not change its figures.
            shown = re.sub(r" --out-root \S+", "", command)
            assert shown in text, f"{where}: `{shown}` is not in the README"


def test_readme_benchmark_commands_name_existing_scripts() -> None:
    text = (ROOT / "README.md").read_text()
    scripts = set(re.findall(r"python (benchmarks/\w+\.py)", text))
    assert scripts, "the README runs the benchmarks"
    missing = [s for s in scripts if not (ROOT / s).is_file()]
    assert not missing, missing
