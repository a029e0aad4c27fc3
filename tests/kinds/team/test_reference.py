"""The hand-written reference team: a tree of Table 6.4's grammar that fights.

It is the yardstick ``benchmarks/marl_ceiling.py`` compares evolved teams with, so it must
stay a valid tree of the grammar's form, fight as a fixed team, and have leaves that one
IQL evaluation learns (on the native engine: the real game, exact against magent2).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

pytest.importorskip("numba")

from dtcc.kinds.team import testing  # noqa: E402
from dtcc.kinds.team.reference import (  # noqa: E402
    fighting_rule,
    fighting_structure,
    learned_team,
    rule_team,
)

SPLIT = re.compile(r"if x\[(\d+)\] < (0\.\d) then")


def test_the_rule_is_in_table_6_4s_grammar() -> None:
    for k in range(12):
        splits = SPLIT.findall(fighting_rule(k))
        assert len(splits) == 17
        assert all(0 <= int(f) <= 33 and 0.1 <= float(t) <= 0.9 for f, t in splits)
        assert fighting_structure(k).count("leaf") == 18 and "action" not in \
            fighting_structure(k)


def test_the_fixed_rule_fights_and_random_does_not() -> None:
    team = rule_team(500)
    fixed, _ = testing.test_team(team, 20, 0)
    assert fixed["kills_mean"] >= 6
    assert testing.test_random(team, 20, 0)["kills_mean"] < 1


def test_one_evaluation_learns_leaves_that_fight() -> None:
    team, train_kills = learned_team(500, 100, 0)
    tested, _ = testing.test_team(team, 20, 0)
    assert train_kills > 2 and tested["kills_mean"] >= 4


def test_a_simplified_team_reports_its_simplified_trees(tmp_path: Path) -> None:
    """The rule's 17 splits shrink under visit pruning; the file's metrics must follow."""
    from dtcc.cli import main
    from dtcc.ir import walk
    from dtcc.kinds.team.team import load_team
    from dtcc.metrics import complexity

    source, out = tmp_path / "rule.team.json", tmp_path / "simple.team.json"
    rule_team(100).save(source)
    assert main(["simplify", str(source), "-o", str(out), "--episodes", "3"]) == 0
    simplified = load_team(out)
    assert any(complexity(a.tree) < complexity(b.tree)
               for a, b in zip(simplified.agents, load_team(source).agents, strict=True))
    for agent in simplified.agents:
        assert agent.metrics["complexity_M"] == complexity(agent.tree)
        assert agent.metrics["splits"] == float(len(walk.splits(agent.tree)))

