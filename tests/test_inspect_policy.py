"""``dtcc inspect POLICY`` on a real policy file (the quick-CartPole fixture)."""

import json
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.metrics import complexity
from dtcc.policy import load

FIXTURE = Path(__file__).parent / "data" / "quick_cartpole.policy.json"


def test_inspect_policy_json_matches_the_metrics(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["inspect", str(FIXTURE), "--json"]) == 0
    shown = json.loads(capsys.readouterr().out)
    policy = load(FIXTURE)
    assert shown["complexity_M"] == complexity(policy.program.tree)
    assert shown["splits"] == policy.metrics["splits"] and shown["depth"] == policy.metrics["depth"]
    assert shown["inputs_used"]


def test_inspect_policy_tree_uses_the_task_names(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["inspect", str(FIXTURE)]) == 0
    out = capsys.readouterr().out
    assert "theta" in out and "complexity_M" in out


def test_inspect_bad_file_is_one_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "x.policy.json"
    bad.write_text("{}")
    assert main(["inspect", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dtcc: error: ")
