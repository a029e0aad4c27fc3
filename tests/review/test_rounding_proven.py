"""``simplify --round proven``: a constant moves only within its node's slack (issue 25, 7c).

The empirical rounding keeps the decisions on the visited states and was seen to change
them elsewhere in the bounds. The proven mode rounds a constant only when the exact LP
shows that no state within the bounds that reaches the node lies between the old and the
new constant (the test's outcome is the same for all of them), so the rounded tree decides
exactly as before on every observation in the bounds; the report counts both modes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dtcc.cli import main
from dtcc.ir.interpret import interpret
from dtcc.ir.parse import parse
from dtcc.ir.program import Outputs, Program
from dtcc.ir.walk import leaves
from dtcc.policy import LeafStats, Policy, load
from dtcc.review.rounding import round_constants, round_proven
from dtcc.tasks import get_task

# Under position < -0.61234, "position < 0.123456" is true for every state: its constant
# may become 0.1. The root's and velocity's constants split reachable states: they stay.
TEXT = ("if position < -0.61234 then (if position < 0.123456 then action(0) else action(2)) "
        "else (if velocity > 0.0123456 then action(2) else action(1))")
TASK = get_task("MountainCar-v0")


def _policy() -> Policy:
    tree = parse(TEXT, TASK.signature)
    program = Program(TASK.inputs, tree, Outputs("discrete", TASK.actions), task_id=TASK.id)
    return Policy(program, {leaf.id: LeafStats(action=leaf.output.k)  # type: ignore[union-attr]
                            for leaf in leaves(tree)})


def _grid() -> list[tuple[float, float]]:
    (plo, phi), (vlo, vhi) = TASK.enforced
    rng = np.random.default_rng(0)
    points = [(float(p), float(v)) for p in np.linspace(plo, phi, 181)
              for v in np.linspace(vlo, vhi, 141)]
    points += [(-0.61234, float(v)) for v in np.linspace(vlo, vhi, 50)]
    points += [(float(p), 0.0123456 + d) for p in rng.uniform(plo, phi, 50)
               for d in (-1e-3, -1e-9, 0.0, 1e-9, 1e-3)]
    return points


def test_proven_rounding_moves_only_constants_with_slack() -> None:
    tree = _policy().program.tree
    done = round_proven(tree, TASK.enforced)
    assert [(c.before, c.after) for c in done.changes] == [(0.123456, 0.1)]
    for point in _grid():
        assert interpret(done.tree, point).output == interpret(tree, point).output


def test_empirical_rounding_changes_a_decision_the_proven_one_keeps() -> None:
    tree = _policy().program.tree
    visited = [(-0.5, 0.03), (-0.5, 0.0), (-0.7, 0.0), (-0.3, -0.02)]
    empirical = round_constants(tree, visited)
    assert len(empirical.changes) > len(round_proven(tree, TASK.enforced).changes)
    assert any(interpret(empirical.tree, p).output != interpret(tree, p).output
               for p in _grid())  # in bounds, not visited: the empirical mode is not a proof


def test_bare_constant_interior_to_the_reach_is_never_moved() -> None:
    tree = parse("if velocity > 0.0123456 then action(2) else action(1)", TASK.signature)
    assert round_proven(tree, TASK.enforced).changes == ()


@pytest.mark.e2e
def test_cli_round_proven_and_round_alone(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    source = tmp_path / "p.policy.json"
    _policy().save(source)
    proven, empirical = tmp_path / "proven.policy.json", tmp_path / "empirical.policy.json"
    base = ["simplify", str(source), "--episodes", "2", "--proof-only"]
    assert main([*base, "-o", str(proven), "--round", "proven"]) == 0
    text = capsys.readouterr().out
    # deadcode (run first) removed the redundant split that had slack; what is left splits
    # the states reaching each node, so the proven mode rounds nothing, the empirical two.
    assert "rounded 0 constants (proven" in text
    assert "the empirical mode rounds 2 constants" in text
    assert load(proven).provenance["passes"][-1].startswith("round(proven")
    assert main([*base, "-o", str(empirical), "--round"]) == 0
    text = capsys.readouterr().out
    assert "rounded 2 constants (empirical" in text and "the proven mode rounds 0" in text
    assert load(empirical).provenance["passes"][-1].startswith("round(2 episodes")
    assert main([*base, "-o", str(tmp_path / "x.policy.json"), "--round", "always"]) == 2
    assert main(["simplify", "--round", "proven", str(source), "-o", str(tmp_path / "y.json"),
                 "--episodes", "2", "--proof-only"]) == 0  # the mode before POLICY too
    assert main([*base, "-o", str(tmp_path / "z.policy.json"), "proven"]) == 2
