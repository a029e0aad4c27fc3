"""Issue 10 items 7, 10, 11, 12b: each malformed field is refused at load with one line."""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from dtcc.errors import PolicyError
from dtcc.ir import parse
from dtcc.ir.program import InputSpec, Outputs, Program
from dtcc.policy import LeafStats, Policy, load, loads
from tests.policy.helpers import cartpole_doc, iris_policy, learned_cartpole

Edit = Callable[[dict[str, Any]], object]


def _text(edit: Edit) -> str:
    doc = copy.deepcopy(cartpole_doc())
    edit(doc)
    return json.dumps(doc)  # NaN and inf are written as the tokens NaN, Infinity


def _learned(doc: dict[str, Any], action: int) -> None:
    doc["tree"]["then"]["else"]["output"] = {"learned": None}
    doc["leaves"]["1"]["action"] = action


BIG = "9" * 400
CASES: list[tuple[str, str, str]] = [
    # item 10: tracebacks
    ("400-digit constant", json.dumps(cartpole_doc()).replace('"const": -0.018',
                                                               f'"const": {BIG}'),
     "tree.if.args[1].const: must be a finite number, got an integer of 400 digits"),
    ("5000-digit constant", json.dumps(cartpole_doc()).replace('"const": -0.018',
                                                                f'"const": {BIG * 13}'),
     "not a readable JSON number"),
    ("q a number", _text(lambda d: d["leaves"]["1"].update(q=5)),
     "leaves.1.q: expected a list, got an integer"),
    ("NaN in visits", _text(lambda d: d["leaves"]["1"].update(visits=[float("nan"), 1])),
     "leaves.1.visits[0]: expected an integer"),
    ("1e999 in visits", json.dumps(cartpole_doc()).replace('"visits": [1399, 44]',
                                                            '"visits": [1e999, 44]'),
     "leaves.1.visits[0]: expected an integer"),
    ("solved_share a string", _text(lambda d: d["metrics"].update(solved_share="0.9")),
     "metrics.solved_share: expected a number or null, got a string"),
    ("passes = 5", _text(lambda d: d["provenance"].update(passes=5)),
     "provenance.passes: expected a list or null, got an integer"),
    ('passes = "abc"', _text(lambda d: d["provenance"].update(passes="abc")),
     "provenance.passes: expected a list or null, got a string"),
    # item 11: silently wrong
    ("coverage NaN", _text(lambda d: d["leaves"]["1"].update(coverage=float("nan"))),
     "leaves.1.coverage: must be a finite number, got nan"),
    ("coverage -5", _text(lambda d: d["leaves"]["1"].update(coverage=-5)),
     "leaves.1.coverage: must be in [0.0, 1.0], got -5"),
    ("learned leaf, action 5", _text(lambda d: _learned(d, 5)),
     "leaves.1.action: 5 is out of range (the policy has 2 discrete outputs)"),
    ("5 inputs for CartPole", _text(lambda d: d["task"]["inputs"].append({"name": "extra"})),
     "task.inputs: declares 5 inputs but CartPole-v1 observes 4"),
    # item 7: duplicate input names
    ("two inputs named x", _text(lambda d: d["task"]["inputs"][1].update(name="x")),
     "task.inputs[1].name: 'x' is already the name of input 0"),
    # 12b: a lone surrogate is valid JSON but cannot be written as UTF-8
    ("lone surrogate", json.dumps(cartpole_doc()).replace('"m/s"', '"\\ud800"'),
     "task.inputs[1].unit: not valid Unicode"),
    ("NaN token in the tree", json.dumps(cartpole_doc()).replace('"const": -0.018',
                                                                  '"const": NaN'),
     "tree.if.args[1].const: must be a finite number, got nan"),
    ("nested too deeply", '{"format": "dtcc.policy/1", "task": ' + "[" * 50_000 + "]" * 50_000
     + "}", "JSON nested too deeply"),
    ("leaf key 01", _text(lambda d: d["leaves"].update({"01": d["leaves"].pop("1")})),
     "leaves: key '01' is not a leaf id"),
    ("input bounds reversed", _text(lambda d: d["task"]["inputs"][0].update(low=5, high=-5)),
     "task.inputs[0]: low 5.0 > high -5.0"),
    ("test_std negative", _text(lambda d: d["metrics"].update(test_std=-1)),
     "metrics.test_std: must be >= 0.0"),
    ("seed negative", _text(lambda d: d["provenance"].update(seed=-1)),
     "provenance.seed: must be >= 0"),
]


@pytest.mark.parametrize(("text", "message"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_malformed_field_is_one_policy_error(text: str, message: str) -> None:
    with pytest.raises(PolicyError) as info:
        loads(text, "p.json")
    line = str(info.value)
    assert line.startswith("p.json: ") and "\n" not in line, line
    assert message in line, line


def test_the_valid_file_still_loads() -> None:
    policy = loads(json.dumps(cartpole_doc()), "p.json")
    assert len(policy.leaves) == 13 and policy.metrics["solved_share"] == 0.99


def test_policy_from_a_program_alone_round_trips(tmp_path: Path) -> None:
    """12b: ``Policy(program).save()`` wrote ``"leaves": {}``, which ``load`` refused."""
    program = Program((InputSpec("a"), InputSpec("b")), parse("if x[0] < x[1] then action(1) "
                                                              "else action(0)"),
                      Outputs("discrete", ("no", "yes")), task_id="mine")
    again = load(Policy(program).save(tmp_path / "p.policy.json"))
    assert again == Policy(program)


@pytest.mark.parametrize("make", [learned_cartpole, iris_policy])
def test_built_policies_round_trip(make: Callable[[], Policy], tmp_path: Path) -> None:
    assert load(make().save(tmp_path / "p.policy.json")) == make()


def test_save_refuses_what_load_would_refuse(tmp_path: Path) -> None:
    """A NaN coverage used to reach ``json.dumps(allow_nan=False)`` as a ValueError."""
    policy = learned_cartpole()
    bad = Policy(policy.program, {**policy.leaves, 0: LeafStats(0, (1.0, 0.0), (5, 1),
                                                              float("nan"))})
    with pytest.raises(PolicyError, match=r"leaves\.0\.coverage: must be a finite number"):
        bad.save(tmp_path / "p.policy.json")
    assert not (tmp_path / "p.policy.json").exists()
