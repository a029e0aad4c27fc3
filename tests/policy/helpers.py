"""Valid policy documents to mutate, and a runner for the CLI in a subprocess."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

from dtcc.ir import parse
from dtcc.ir.program import Features, InputSpec, Outputs, Program, Signature
from dtcc.policy import LeafStats, Policy

DATA = Path(__file__).resolve().parent.parent / "data"
IRIS = Path(__file__).resolve().parent.parent.parent / "examples" / "data" / "iris.csv"


def cartpole_doc() -> dict[str, Any]:
    """A real evolved CartPole policy (every field filled)."""
    data: dict[str, Any] = json.loads((DATA / "quick_cartpole.policy.json").read_text())
    return data


def learned_cartpole() -> Policy:
    """``leaf`` leaves whose actions are in the leaf table (what ``dtcc compile`` accepts)."""
    tree = parse("if theta < 0 then leaf else if omega < 0 then leaf else leaf",
                 Signature(("x", "v", "theta", "omega"), "discrete", 2))
    program = Program(_cartpole_inputs(), tree, Outputs("discrete", ("push_left", "push_right")),
                      task_id="CartPole-v1")
    stats = {0: LeafStats(0, (1.0, 0.0), (5, 1)), 1: LeafStats(0, (0.6, 0.5), (3, 2)),
             2: LeafStats(1, (0.0, 1.0), (0, 9))}
    return Policy(program, stats, {"train_mean": 40.0}, {"seed": 1, "passes": []})


def _cartpole_inputs() -> tuple[InputSpec, ...]:
    return (InputSpec("x", "cart position", "m", -4.8, 4.8), InputSpec("v"),
            InputSpec("theta", "pole angle", "rad", -0.42, 0.42), InputSpec("omega"))


def iris_policy() -> Policy:
    """A small iris classifier over the CSV's own column names (min-max features)."""
    names = ("sepal_length", "sepal_width", "petal_length", "petal_width")
    labels = ("sepal length (cm)", "sepal width (cm)", "petal length (cm)", "petal width (cm)")
    bounds = ((4.3, 7.9), (2.0, 4.4), (1.0, 6.9), (0.1, 2.5))
    inputs = tuple(InputSpec(n, lab, "cm", lo, hi)
                   for n, lab, (lo, hi) in zip(names, labels, bounds, strict=True))
    outputs = Outputs("classes", ("setosa", "versicolor", "virginica"))
    # x[2] < 0.2 then x[2] < 0.25: the inner test is always true, deadcode removes it.
    tree = parse("if x[2] < 0.2 then (if x[2] < 0.25 then action(0) else action(1)) "
                 "else if x[3] < 0.7 then action(1) else action(2)",
                 Signature(names, "classes", 3))
    program = Program(inputs, tree, outputs, features=Features("minmax"),
                      task_id="iris:target", task_kind="tabular")
    return Policy(program, metrics={"test_mean": 0.9, "test_episodes": 30},
                  provenance={"seed": 0, "passes": ["merge"]})


def dtcc(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``dtcc ARGS`` in a fresh interpreter."""
    return subprocess.run([sys.executable, "-m", "dtcc.cli", *args], capture_output=True,
                          text=True, timeout=300, cwd=cwd)


def one_error_line(result: subprocess.CompletedProcess[str], *fragments: str) -> str:
    """Exit 2, one stderr line ``dtcc: error: …`` holding ``fragments``, no traceback."""
    assert "Traceback" not in result.stderr, result.stderr
    assert result.returncode == 2, (result.returncode, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("dtcc: error: "), lines[0]
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]
