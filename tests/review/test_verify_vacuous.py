"""``verify`` never proves a claim about nothing (issue 25, item 7).

θ never leaves ±0.419 rad in CartPole's enforced bounds, so ``theta > 1`` and the pair
``theta > 0.1``, ``theta < 0.05`` describe no observation at all: "holds on all 13 paths"
would be true and worthless. Such a region gets its own verdict, ``vacuous``, with its own
exit status; an assumption that is true everywhere within the bounds (its boundary lies
outside them) is reported as restricting nothing.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.commands.verify import EXIT
from dtcc.policy import load
from dtcc.review import verify

CARTPOLE = Path(__file__).parents[1] / "data" / "quick_cartpole.policy.json"
EXPECT = "action == push_right"


def test_an_assumption_outside_the_bounds_is_vacuous() -> None:
    result = verify(load(CARTPOLE), ["theta > 1"], EXPECT)
    assert result.verdict == "vacuous" and result.counterexample is None
    assert result.outside == (("theta > 1", "never"),)


def test_contradictory_assumptions_are_vacuous() -> None:
    result = verify(load(CARTPOLE), ["theta > 0.1", "theta < 0.05"], EXPECT)
    assert result.verdict == "vacuous" and result.outside == ()
    oblique = verify(load(CARTPOLE), ["theta + x > 5", "theta < 0.05", "x < 4.5"],
                     EXPECT)
    assert oblique.verdict == "vacuous"  # an empty region the bare tests alone do not show


def test_an_assumption_true_everywhere_in_the_bounds_is_reported() -> None:
    plain = verify(load(CARTPOLE), ["theta > 0.1", "omega > -0.3"], EXPECT)
    wide = verify(load(CARTPOLE), ["theta > 0.1", "omega > -0.3", "theta < 1"], EXPECT)
    assert plain.verdict == wide.verdict == "holds"
    assert plain.outside == () and wide.outside == (("theta < 1", "always"),)
    assert wide.to_json()["outside"] == [{"assumption": "theta < 1", "within_bounds": "always"}]


def test_a_region_touching_the_bound_is_not_vacuous() -> None:
    # theta >= 0.41887903213500977 (the bound itself) is one value of theta: not empty.
    result = verify(load(CARTPOLE), ["theta >= 0.41887903213500977"], "action == push_left",
                    confirm=False)
    assert result.verdict == "fails"
    assert verify(load(CARTPOLE), ["theta > 0.41887903213500977"], EXPECT).verdict == "vacuous"


def test_cli_vacuous_text_json_and_exit(capsys: pytest.CaptureFixture[str]) -> None:
    assert EXIT["vacuous"] not in (EXIT["holds"], EXIT["fails"], EXIT["unknown"], 2)
    args = ["verify", str(CARTPOLE), "--expect", EXPECT]
    assert main([*args, "--assume", "theta > 1"]) == EXIT["vacuous"]
    text = capsys.readouterr().out
    assert text.startswith("vacuous:") and "theta > 1" in text and "proven" not in text
    assert main([*args, "--json", "--assume", "theta > 0.1", "--assume", "theta < 0.05"]) \
        == EXIT["vacuous"]
    data = json.loads(capsys.readouterr().out)
    assert data["verdict"] == "vacuous" and data["outside"] == []


def test_real_cli_exit_status() -> None:
    done = subprocess.run([sys.executable, "-m", "dtcc.cli", "verify", str(CARTPOLE), "--expect",
                           EXPECT, "--assume", "theta > 1"], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == EXIT["vacuous"], done.stderr
    assert "vacuous" in done.stdout and "theta" in done.stdout
