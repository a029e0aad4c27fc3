"""Issue 10 items 10, 11, 12b, 19 through the commands: one line and exit 2, or a right answer."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest

from dtcc.cli import main
from dtcc.errors import PolicyError
from dtcc.ir import to_text
from dtcc.ir.nodes import Learned
from dtcc.ir.walk import leaves
from dtcc.kinds.tabular.simplify import simplify_table
from dtcc.passes.simplify import simplify
from dtcc.policy import load
from dtcc.rl.scoring import check_fits
from dtcc.tasks import get_task
from tests.policy.helpers import (
    IRIS,
    cartpole_doc,
    dtcc,
    iris_policy,
    learned_cartpole,
    one_error_line,
)


def _write(tmp_path: Path, doc: dict[str, Any], name: str = "p") -> str:
    path = tmp_path / f"{name}.policy.json"
    path.write_text(json.dumps(doc))
    return str(path)


def _edited(**edits: Any) -> dict[str, Any]:
    doc = copy.deepcopy(cartpole_doc())
    for dotted, value in edits.items():
        *keys, last = dotted.split("__")
        node = doc
        for key in keys:
            node = node[int(key)] if isinstance(node, list) else node[key]
        node[last] = value
    return doc


# (command, edits to the valid policy, fragment of the error line)
CLI_CASES = [
    (("compile", "-t", "markdown"), {"leaves__1__coverage": float("nan")},
     "leaves.1.coverage: must be a finite number"),
    (("compile", "-t", "python"), {"metrics__solved_share": "high"}, "metrics.solved_share"),
    (("compile", "-t", "c"), {"task__inputs__1__name": "x"}, "already the name of input 0"),
    (("test", "--episodes", "1"), {"leaves__1__q": 5}, "leaves.1.q: expected a list"),
    (("simplify", "--episodes", "1", "-o", "{tmp}/s.policy.json"), {"provenance__passes": 5},
     "provenance.passes: expected a list or null"),
    (("inspect",), {"leaves__1__visits": [float("inf"), 1]}, "leaves.1.visits[0]"),
]


@pytest.mark.e2e
@pytest.mark.parametrize(("command", "edits", "fragment"), CLI_CASES,
                         ids=[f"{c[0][0]}-{next(iter(c[1]))}" for c in CLI_CASES])
def test_bad_field_is_one_error_line(command: tuple[str, ...], edits: dict[str, Any],
                                     fragment: str, tmp_path: Path) -> None:
    path = _write(tmp_path, _edited(**edits))
    args = [a.format(tmp=tmp_path) for a in command]
    one_error_line(dtcc(args[0], path, *args[1:], "--out-dir", str(tmp_path / "out"))
                   if args[0] == "compile" else dtcc(args[0], path, *args[1:]), fragment)
    assert not (tmp_path / "out").exists() and not (tmp_path / "s.policy.json").exists()


@pytest.mark.e2e
@pytest.mark.parametrize("command", [("test",), ("simplify", "-o", "s.policy.json")])
def test_negative_seed_is_one_error_line(command: tuple[str, ...], tmp_path: Path) -> None:
    path = _write(tmp_path, cartpole_doc())
    one_error_line(dtcc(command[0], path, "--seed", "-1", "--episodes", "1", *command[1:],
                        cwd=tmp_path), "--seed: must be >= 0, got -1")


@pytest.mark.e2e
def test_five_inputs_for_cartpole_is_refused_by_test(tmp_path: Path) -> None:
    doc = _edited()
    doc["task"]["inputs"].append({"name": "extra"})
    one_error_line(dtcc("test", _write(tmp_path, doc), "--episodes", "1"),
                   "declares 5 inputs but CartPole-v1 observes 4")


def test_a_generic_task_with_another_observation_size_is_refused() -> None:
    """Acrobot is not built in: the check happens at test time, against the real env."""
    policy = learned_cartpole()
    with pytest.raises(PolicyError, match="declares 4 inputs but Acrobot-v1 observes 6"):
        check_fits(policy, get_task("Acrobot-v1"))


def test_simplify_accepts_learned_leaves_as_compile_does() -> None:
    """12b: ``leaf`` leaves with actions in the leaf table; leaves 0 and 1 both push left."""
    result = simplify(learned_cartpole(), get_task("CartPole-v1"), 3, 0, proof_only=True)
    assert to_text(result.policy.program.tree) == "if x[2] < 0.0 then action(0) else " \
        "if x[3] < 0.0 then action(0) else action(1)"
    assert result.policy.leaves[2].action == 1


@pytest.mark.e2e
def test_simplify_cli_on_learned_leaves(tmp_path: Path) -> None:
    path = learned_cartpole().save(tmp_path / "p.policy.json")
    result = dtcc("simplify", str(path), "--episodes", "3", "-o", str(tmp_path / "s.json"))
    assert result.returncode == 0, result.stderr
    tree = load(tmp_path / "s.json").program.tree
    assert not any(isinstance(leaf.output, Learned) for leaf in leaves(tree))


def test_tabular_simplify_keeps_every_decision_and_scores_on_data() -> None:
    result = simplify_table(iris_policy(), IRIS)
    assert result.before.splits == 3 and result.after.splits == 2  # x[2] < 0.25 was implied
    assert result.before.test_mean == result.after.test_mean is not None
    assert result.policy.metrics["test_mean"] == 0.9  # held-out score: still exact
    assert result.policy.provenance["passes"] == ["merge", "algebra", "deadcode", "merge"]


def test_tabular_simplify_from_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = iris_policy().save(tmp_path / "iris.policy.json")
    out = tmp_path / "simple.policy.json"
    assert main(["simplify", str(path), "-o", str(out), "--data", str(IRIS)]) == 0
    assert load(out).metrics["splits"] == 2
    assert main(["simplify", str(path), "-o", str(out), "--force"]) == 0  # proven passes only
    capsys.readouterr()
    assert main(["simplify", str(learned_cartpole().save(tmp_path / "c.policy.json")),
                 "-o", str(out), "--data", str(IRIS), "--force"]) == 2
    assert "--data: applies to tabular policies" in capsys.readouterr().err


def test_test_data_says_every_row_is_scored(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    """Item 19: the 150 rows scored include the training rows; the output says so."""
    path = str(iris_policy().save(tmp_path / "iris.policy.json"))
    assert main(["test", path, "--data", str(IRIS), "--json"]) == 0
    scores = json.loads(capsys.readouterr().out)
    assert scores["rows"] == 150 and "training rows included" in scores["scope"]
    assert main(["test", path, "--data", str(IRIS)]) == 0
    assert "training rows included" in capsys.readouterr().out


def test_test_data_json_never_prints_nan(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    """No known label once made balanced accuracy NaN (not JSON); now it is refused."""
    table = IRIS.read_text().replace("setosa", "s").replace("versicolor", "v") \
        .replace("virginica", "g")
    (tmp_path / "unknown.csv").write_text(table)
    path = str(iris_policy().save(tmp_path / "iris.policy.json"))
    assert main(["test", path, "--data", str(tmp_path / "unknown.csv"), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "NaN" not in captured.err
    assert "150 rows have labels the policy does not know" in captured.err
