"""Options a team file cannot honour are refused in one line (issue 25, item 9).

``--noise``, ``--record`` and the regions options are gymnasium-policy tools; given a team
file they must say so rather than be silently ignored.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.kinds.team.reference import rule_team


@pytest.fixture()
def team(tmp_path: Path) -> Path:
    path = tmp_path / "rule.team.json"
    rule_team(50).save(path)
    return path


@pytest.mark.parametrize(("options", "named"), [
    (["--noise", "0.1"], "--noise does not apply"),
    (["--record"], "--record does not apply"),
    (["--noise", "0.1", "--regions"], "--noise, --regions do not apply"),
])
def test_team_files_refuse_policy_only_options(team: Path, options: list[str], named: str,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["test", str(team), "--episodes", "1", *options]) == 2
    err = capsys.readouterr().err.strip()
    assert named in err and "team files" in err and "\n" not in err
