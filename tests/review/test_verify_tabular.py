"""``verify`` on tabular policies reads their tests within the data's range (issue 25, item 8).

A tabular policy scales each column from the training data's range, ``(x - low) / (high -
low)``, so every test over raw units is linear with rounding; without bounds its rounding
has no margin and every path was "unknown", and counterexamples took values no row has
(``mean_area = -99.4``). The training data's range (recorded as the inputs' bounds) is
now the box, or the user's ``--bound NAME=LOW,HIGH``.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.ir.nodes import Action, Compare, Const, Leaf, Split, Var
from dtcc.ir.program import Features, InputSpec, Outputs, Program
from dtcc.policy import LeafStats, Policy
from dtcc.review import verify

DATA = Path(__file__).parents[2] / "examples" / "data" / "breast_cancer.csv"
COLUMNS = ("mean area", "worst area", "mean texture")


def _ranges() -> list[tuple[float, float]]:
    with DATA.open(encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    return [(min(float(r[c]) for r in rows), max(float(r[c]) for r in rows)) for c in COLUMNS]


def _policy() -> Policy:
    """n(worst area) > 0.3 → malignant; else n(mean area) < 0.2 → benign; else malignant."""
    inputs = tuple(InputSpec(c.replace(" ", "_"), c, "", lo, hi)
                   for c, (lo, hi) in zip(COLUMNS, _ranges(), strict=True))
    tree = Split(Compare(">", Var(1), Const(0.3)), Leaf(0, Action(1)),
                 Split(Compare("<", Var(0), Const(0.2)), Leaf(1, Action(0)), Leaf(2, Action(1))))
    program = Program(inputs, tree, Outputs("classes", ("benign", "malignant")),
                      Features("minmax"), task_id="breast_cancer:target", task_kind="tabular")
    return Policy(program, {i: LeafStats(action=k) for i, k in enumerate((1, 0, 1))})


def test_a_true_rule_is_proven_within_the_training_range() -> None:
    result = verify(_policy(), ["worst_area > 2000"], "class == malignant")
    assert result.verdict == "holds", result
    assert result.box == tuple(_ranges()) and "training" in result.bounds


@pytest.mark.c_lang
def test_counterexamples_lie_within_the_training_range() -> None:
    result = verify(_policy(), ["worst_area < 1000"], "class == benign")
    assert result.verdict == "fails" and result.counterexample is not None
    for value, (lo, hi) in zip(result.counterexample, _ranges(), strict=True):
        assert lo <= value <= hi
    assert result.confirmed is not None and result.confirmed["c"] == "1"


def test_user_bounds_replace_the_training_range(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "cancer.policy.json"
    _policy().save(path)
    args = ["verify", str(path), "--expect", "class == malignant", "--assume",
            "worst_area > 2000", "--json"]
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["verdict"] == "holds" and data["box"][1] == list(_ranges()[1])
    assert main([*args, "--bound", "worst_area=0,10000", "--bound", "mean_area=-1e6,1e6"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["box"][1] == [0.0, 10000.0] and data["box"][0] == [-1e6, 1e6]
    assert "--bound" in data["bounds"]
    assert main([*args[:-1], "--bound", "worst_area=0,10000"]) == 0
    assert "the training data's range" in capsys.readouterr().out
    assert main([*args, "--bound", "radius=0,1"]) == 2
    assert main([*args, "--bound", "worst_area=5,1"]) == 2
