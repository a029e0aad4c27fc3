"""``simplify --round``: shorter constants, no decision changed on the visited states."""

from __future__ import annotations

from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.emit import render
from dtcc.ir.interpret import interpret
from dtcc.ir.nodes import Const
from dtcc.ir.parse import parse
from dtcc.ir.program import Outputs, Program
from dtcc.ir.walk import leaves, splits
from dtcc.policy import LeafStats, Policy, load
from dtcc.review.rounding import round_constants, significant, visited_states
from dtcc.rl.scoring import test_policy
from dtcc.tasks import get_task

TEXT = ("if theta < -0.0181234567891 then action(0) else "
        "if omega < -0.346123456789 then action(0) else action(1)")


def _policy() -> Policy:
    task = get_task("CartPole-v1")
    tree = parse(TEXT, task.signature)
    program = Program(task.inputs, tree, Outputs("discrete", task.actions), task_id=task.id)
    return Policy(program, {leaf.id: LeafStats(action=leaf.output.k)  # type: ignore[union-attr]
                            for leaf in leaves(tree)})


def test_significant_digits() -> None:
    assert [significant(v) for v in (0.018, -0.346, 1.0, 0.30000000000000004)] == [2, 3, 1, 17]


@pytest.mark.e2e
def test_rounding_keeps_every_visited_decision_and_the_score() -> None:
    policy, task = _policy(), get_task("CartPole-v1")
    states = visited_states(policy, task, 5, seed=0)
    done = round_constants(policy.program.tree, states)
    assert done.changes and done.digits_saved >= 10
    for split in splits(done.tree):
        assert isinstance(split.test.right, Const) and significant(split.test.right.value) <= 4
    for state in states:
        assert interpret(done.tree, state).output == interpret(policy.program.tree, state).output
    rounded = Policy(Program(task.inputs, done.tree, policy.program.outputs, task_id=task.id),
                     policy.leaves)
    assert test_policy(rounded, task, 5, 0).mean == test_policy(policy, task, 5, 0).mean


@pytest.mark.e2e
def test_simplify_round_cli_reports_and_the_rule_sheet_says_so(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source, out = tmp_path / "p.policy.json", tmp_path / "r.policy.json"
    _policy().save(source)
    assert main(["simplify", str(source), "-o", str(out), "--episodes", "5", "--proof-only",
                 "--round"]) == 0
    text = capsys.readouterr().out
    assert "significant digits saved" in text and "-0.0181234567891 ->" in text
    result = load(out)
    assert result.provenance["rounded"] and result.provenance["passes"][-1].startswith("round(")
    sheet = render(result, "markdown")["policy.md"]
    assert "Rounded constants" in sheet and "`-0.0181234567891`" in sheet
