"""``verify`` on the README's CartPole policy, and its LP cross-checked by dense sampling."""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from dtcc.cli import main
from dtcc.ir.execute import act
from dtcc.ir.nodes import Tree
from dtcc.ir.parse import parse
from dtcc.ir.program import Outputs, Program
from dtcc.ir.walk import leaves
from dtcc.policy import LeafStats, Policy, load
from dtcc.review import verify
from dtcc.tasks import get_task
from tests.passes.hostile import random_tree

CARTPOLE = Path(__file__).parents[1] / "data" / "quick_cartpole.policy.json"
TRUE = (["theta > 0.1", "omega > -0.3"], "action == push_right")
FALSE = (["theta > 0.1"], "action == push_right")


def test_true_property_is_proven_on_every_path() -> None:
    result = verify(load(CARTPOLE), *TRUE)
    assert result.verdict == "holds" and result.paths == 13 and result.counterexample is None


@pytest.mark.c_lang
def test_false_property_is_refuted_and_python_and_c_agree() -> None:
    policy = load(CARTPOLE)
    result = verify(policy, *FALSE)
    assert result.verdict == "fails" and result.counterexample is not None
    obs = result.counterexample
    assert obs[2] > 0.1  # the assumption holds at the counterexample
    assert result.confirmed == {"interpreter": "0", "python": "0", "c": "0"}
    from dtcc.emit import resolve

    assert act(resolve(policy), obs) == 0  # push_left, not push_right


@pytest.mark.c_lang
def test_cli_json_and_exit_status(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["verify", str(CARTPOLE), "--json", "--expect"]
    assert main([*args, TRUE[1], "--assume", TRUE[0][0], "--assume", TRUE[0][1]]) == 0
    holds = json.loads(capsys.readouterr().out)
    assert holds["verdict"] == "holds" and holds["counterexample"] is None and holds["paths"] == 13
    assert main([*args, FALSE[1], "--assume", FALSE[0][0]]) == 1
    fails = json.loads(capsys.readouterr().out)
    assert fails["verdict"] == "fails" and len(fails["counterexample"]) == 4
    assert main(["verify", str(CARTPOLE), "--expect", "action == fly"]) == 2


def _policy(tree: Tree) -> Policy:
    task = get_task("MountainCar-v0")
    program = Program(task.inputs, tree, Outputs("discrete", task.actions), task_id=task.id)
    return Policy(program, {leaf.id: LeafStats(action=leaf.output.k)  # type: ignore[union-attr]
                            for leaf in leaves(tree)})


def test_non_linear_tests_give_unknown_never_a_proof(capsys: pytest.CaptureFixture[str]) -> None:
    # x*x < -1 never holds, but the LP cannot read it: not decided, and no counterexample.
    policy = _policy(parse("if position * position < -1 then action(1) else action(0)",
                           get_task("MountainCar-v0").signature))
    result = verify(policy, [], "action == left", search=300, confirm=False)
    assert result.verdict == "unknown" and result.undecided == 1
    assert result.tried is not None and result.tried["samples"] == 300
    # ...but a reachable non-linear violation is found by the search and confirmed.
    found = _policy(parse("if position * velocity < 0.01 then action(1) else action(0)",
                          get_task("MountainCar-v0").signature))
    assert verify(found, [], "action == left", confirm=False).verdict == "fails"


BOX = ((-1.0, 1.0), (-1.0, 1.0))
GRID = np.linspace(-1.0, 1.0, 101)


def _dense(policy: Policy, assume: Callable[[float, float], bool], bad: int) -> bool:
    """Whether some sampled observation satisfies the assumption and gets action ``bad``."""
    from dtcc.emit import resolve

    program = resolve(policy)
    points = [(a, b) for a in GRID for b in GRID]
    rng = np.random.default_rng(0)
    points += [tuple(p) for p in rng.uniform(-1, 1, size=(3000, 2))]
    return any(assume(a, b) and act(program, (a, b)) == bad for a, b in points)


def _linear_tree(rng: np.random.Generator) -> Tree:
    while True:
        tree = random_tree(rng, 2, int(rng.integers(1, 5)), regression=False)
        text = repr(tree)
        if "1e+308" not in text and "9007199254740992" not in text:
            return tree


def cross_check(trees: int, seed: int) -> tuple[dict[str, int], list[str]]:
    """verify against dense sampling on random trees: verdict counts and mismatches."""
    rng = np.random.default_rng(seed)
    seen = {"holds": 0, "fails": 0, "unknown": 0, "vacuous": 0}
    wrong = []
    for _ in range(trees):
        tree = _linear_tree(rng)
        policy = _policy(tree)
        threshold = float(np.round(rng.uniform(-0.8, 0.8), 2))
        bad = int(rng.integers(3))
        result = verify(policy, [f"position > {threshold}"], f"action != {bad}", search=200,
                        confirm=False, box=BOX)
        seen[result.verdict] += 1
        def above(a: float, b: float, t: float = threshold) -> bool:
            return a > t

        if result.verdict == "holds" and _dense(policy, above, bad):
            wrong.append(f"holds, but sampling breaks it: {tree}")
        if result.verdict == "vacuous" and any(a > threshold for a in GRID):
            wrong.append(f"vacuous, but position > {threshold} holds inside the box: {tree}")
        if result.verdict == "fails" and result.counterexample is not None:
            a, b = result.counterexample
            if not (a > threshold and act(policy.program, (a, b)) == bad):
                wrong.append(f"counterexample does not break it: {tree}")
    return seen, wrong


def test_lp_verdicts_match_dense_sampling_on_random_trees() -> None:
    seen, wrong = cross_check(60, seed=1)
    assert not wrong, wrong[:3]
    assert seen["holds"] >= 5 and seen["fails"] >= 5  # both verdicts really occur
    assert seen["unknown"] <= 6 and seen["vacuous"] == 0, seen


def test_the_cross_check_fails_when_the_lp_is_wrong(monkeypatch: pytest.MonkeyPatch) -> None:
    # An LP that calls every region infeasible proves everything: the cross-check must see it.
    monkeypatch.setattr(importlib.import_module("dtcc.review.verify"), "feasible",
                        lambda rows, box, deadline=None: False)
    seen, wrong = cross_check(30, seed=1)
    assert wrong and seen["vacuous"] == 30


def test_oblique_assumption_is_proven_within_bare_bounds() -> None:
    # The bare assumptions bound ω, so the oblique one's rounding has a finite margin.
    assume = ["theta + 0.5 * omega > 0.3", "theta > -0.01", "omega > -0.3", "omega < 5"]
    assert verify(load(CARTPOLE), assume, "action == push_right").verdict == "holds"
    # Without a bound on ω it is still sound: not "holds" unless proven.
    loose = verify(load(CARTPOLE), ["theta + 0.5 * omega > 0.3"], "action == push_right",
                   confirm=False)
    assert loose.verdict == "fails"
