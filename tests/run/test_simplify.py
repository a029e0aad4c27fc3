"""Simplification of a CartPole policy: proven removals vs the thesis' visit pruning."""

import math
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.ir import interpret, parse
from dtcc.ir.program import Features, InputSpec, Outputs, Program
from dtcc.ir.walk import leaves
from dtcc.passes.simplify import proof_bounds, simplify
from dtcc.policy import LeafStats, Policy, load
from dtcc.tasks import get_task, program_inputs

# Inner `x[2] < 1` is implied by `x[2] < 0` (proof); `x[0] > 4.7` is never reached because
# CartPole ends at |x| > 2.4 — but the space allows |x| <= 4.8, so only visits can drop it.
TEXT = ("if x[0] > 4.7 then action(0) else "
        "if x[2] + 0.5 * x[3] < 0 then (if x[2] < 1 then action(0) else action(1)) "
        "else action(1)")


def _policy() -> Policy:
    task = get_task("CartPole-v1")
    tree = parse(TEXT, task.signature)
    program = Program(task.inputs, tree, Outputs("discrete", task.actions), task_id=task.id)
    return Policy(program, {leaf.id: LeafStats(action=leaf.output.k)  # type: ignore[union-attr]
                            for leaf in leaves(tree)})


@pytest.mark.e2e
def test_proven_and_empirical_removals_are_told_apart() -> None:
    task = get_task("CartPole-v1")
    proven = simplify(_policy(), task, episodes=5, proof_only=True)
    assert proven.proven_removed == 1 and proven.empirical_removed == 0
    full = simplify(_policy(), task, episodes=5)
    assert full.proven_removed == 1 and full.empirical_removed == 1
    assert full.after.splits == 1 and full.after.complexity_M < full.before.complexity_M
    assert full.after.test_mean == full.before.test_mean
    shares = [s.coverage for s in full.policy.leaves.values()]
    assert all(c is not None for c in shares) and math.isclose(sum(shares), 1.0)  # type: ignore[arg-type]
    assert full.policy.provenance["passes"][:3] == ["algebra", "deadcode", "merge"]


def test_proven_passes_keep_every_decision_inside_the_bounds() -> None:
    import random

    task = get_task("CartPole-v1")
    policy = _policy()
    after = simplify(policy, task, episodes=1, proof_only=True).policy.program.tree
    rng = random.Random(1)
    for _ in range(5000):
        obs = (rng.uniform(-4.8, 4.8), rng.uniform(-10, 10), rng.uniform(-0.41, 0.41),
               rng.uniform(-10, 10))
        assert (interpret(after, obs).output == interpret(policy.program.tree, obs).output)


def test_minmax_bounds_are_the_space_bounds_mapped() -> None:
    task = get_task("CartPole-v1")
    features = Features("minmax")
    inputs = program_inputs(task, features)
    tree = parse("if x[0] < 0.5 then action(0) else action(1)")
    policy = Policy(Program(inputs, tree, Outputs("discrete", task.actions), features,
                            task_id=task.id))
    bounds = proof_bounds(policy, task)
    # The enforced bounds are the space's, rounded outward to float32.
    assert bounds[0][0] <= 0.0 and 1.0 <= bounds[0][1] and math.isclose(bounds[0][1], 1.0,
                                                                         rel_tol=1e-6)
    assert bounds[1][1] > 1e37  # velocity: bounded by float32 alone


@pytest.mark.e2e
def test_simplify_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = tmp_path / "p.policy.json"
    _policy().save(source)
    out = tmp_path / "s.policy.json"
    assert main(["simplify", str(source), "-o", str(out), "--episodes", "3"]) == 0
    text = capsys.readouterr().out
    assert "1 proven" in text and "1 empirical" in text
    assert load(out).metrics["splits"] == 1
    assert main(["simplify", str(source), "-o", str(out), "--episodes", "0"]) == 2


def test_inputs_keep_their_names() -> None:
    assert [i.name for i in get_task("CartPole-v1").inputs] == ["x", "v", "theta", "omega"]
    assert isinstance(get_task("CartPole-v1").inputs[0], InputSpec)
