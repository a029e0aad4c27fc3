import json
from pathlib import Path

import pytest

from dtcc.errors import PolicyError
from dtcc.ir import parse
from dtcc.ir.program import InputSpec, Outputs, Program
from dtcc.policy import LeafStats, Policy, load, loads


def _policy() -> Policy:
    tree = parse("if x[2] < 0.01 then action(0) else if x[3] > -0.3 then action(1) else action(0)")
    inputs = tuple(InputSpec(n, n, "u", -1.0, 1.0) for n in ("x", "v", "theta", "omega"))
    program = Program(inputs, tree, Outputs("discrete", ("left", "right")), task_id="CartPole-v1")
    leaves = {0: LeafStats(0, (0.5, 0.1), (3, 1)), 1: LeafStats(1, (0.0, 0.2), (0, 4)),
              2: LeafStats(0, (0.3, 0.1), (2, 2))}
    return Policy(program, leaves, {"test_mean": 500.0, "splits": 2, "depth": 2, "leaves": 3},
                  {"seed": 3, "phenotype": "…"})


def test_round_trip(tmp_path: Path) -> None:
    path = _policy().save(tmp_path / "p.policy.json")
    again = load(path)
    assert again == _policy()


def _edited(edit) -> str:  # type: ignore[no-untyped-def]
    doc = _policy().to_json()
    edit(doc)
    return json.dumps(doc)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.update(format="dtcc.policy/2"), "format: expected 'dtcc.policy/1'"),
        (lambda d: d["leaves"].pop("2"), "leaves: leaf ids"),
        (lambda d: d["leaves"]["1"].update(action=0), "leaves.1.action: says 0 but the tree"),
        (lambda d: d["metrics"].update(splits=5), "metrics.splits: says 5 but the tree has 2"),
        (lambda d: d["task"]["inputs"].pop(), "tree.else.if.args[0]: x[3] is out of range"),
        (lambda d: d["task"]["outputs"].update(kind="weird"), "task.outputs.kind: must be one of"),
        (lambda d: d.update(extra=1), "document: unknown key 'extra'"),
        (lambda d: d["tree"].clear(), "tree:"),
        (lambda d: d["task"]["inputs"][0].update(name="not a name"), "is not an identifier"),
    ],
)
def test_inconsistent_files_are_refused(edit, message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(PolicyError) as info:
        loads(_edited(edit), "p.json")
    assert message in str(info.value), str(info.value)
    assert str(info.value).startswith("p.json: ")


def test_not_json(tmp_path: Path) -> None:
    bad = tmp_path / "bad.policy.json"
    bad.write_text("{not json")
    with pytest.raises(PolicyError, match="not valid JSON"):
        load(bad)
