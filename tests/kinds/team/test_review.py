"""The review tools on a team file: one agent's tree over the 34 features, each in [0, 1]."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.kinds.team.team import load_team
from dtcc.metrics import complexity


def _big_agent(team_file: Path) -> tuple[str, int]:
    """The agent with the most splits, and its index."""
    team = load_team(team_file)
    sizes = [complexity(a.tree) for a in team.agents]
    k = max(range(len(sizes)), key=sizes.__getitem__)
    return team.agents[k].name, k


def test_a_team_needs_an_agent_named(team_file: Path, capsys: pytest.CaptureFixture[str]
                                     ) -> None:
    assert main(["inspect", str(team_file)]) == 2
    err = capsys.readouterr().err.strip()
    assert "--agent" in err and "blue_0" in err and "\n" not in err
    assert main(["inspect", str(team_file), "--agent", "red_0"]) == 2
    assert "no agent 'red_0'" in capsys.readouterr().err


def test_inspect_reads_the_named_agents_tree(team_file: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    name, k = _big_agent(team_file)
    assert main(["inspect", str(team_file), "--agent", name, "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["complexity_M"] == complexity(load_team(team_file).agents[k].tree)


def test_verify_and_explain_stay_inside_the_features_range(
        team_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    name, _ = _big_agent(team_file)
    observation = ["0.5"] * 34
    assert main(["explain", str(team_file), "--agent", name, *observation, "--json"]) == 0
    answer = json.loads(capsys.readouterr().out)["answer"]
    status = main(["verify", str(team_file), "--agent", name, "--expect",
                   f"action == {answer}", "--json"])
    result = json.loads(capsys.readouterr().out)
    assert result["box"] == [[0.0, 1.0]] * 34
    if status == 1:  # a counterexample: inside the stage's range, confirmed three ways
        assert all(0.0 <= v <= 1.0 for v in result["counterexample"])
        assert result["answer"] != answer
        assert len(set(result["confirmed"].values())) == 1
    else:
        assert status == 0 and result["verdict"] == "holds"
