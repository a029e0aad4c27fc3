"""verify and explain on continuous-action policies, tabular classifiers and regressions."""

from __future__ import annotations

import pytest

from dtcc.ir.nodes import Action, Compare, Const, Leaf, Slot, Split, Value, Var
from dtcc.ir.program import InputSpec, Outputs, Program
from dtcc.policy import Policy
from dtcc.review import verify
from dtcc.review.explain import explain


def _continuous() -> Policy:
    inputs = (InputSpec("position", "car position x", "m", -1.2, 0.6),
              InputSpec("velocity", "car velocity v", "m/s", -0.07, 0.07))
    tree = Split(Compare(">", Var(1), Const(0.0)), Leaf(0, Slot(1)),
                 Split(Compare("<", Var(0), Const(-0.85)), Leaf(1, Slot(1)), Leaf(2, Slot(0))))
    outputs = Outputs("continuous", ("force",), table=((-1.0,), (1.0,)))
    return Policy(Program(inputs, tree, outputs, task_id="MountainCarContinuous-v0"))


def _classifier() -> Policy:
    inputs = (InputSpec("radius", "mean radius", "mm"), InputSpec("area", "worst area", "mm²"))
    tree = Split(Compare("<", Var(1), Const(876.9)),
                 Split(Compare("<", Var(0), Const(15.0)), Leaf(0, Action(0)), Leaf(1, Action(1))),
                 Leaf(2, Action(1)))
    outputs = Outputs("classes", ("benign", "malignant"))
    return Policy(Program(inputs, tree, outputs, task_id="tabular:cancer", task_kind="tabular"))


@pytest.mark.c_lang
def test_continuous_policy() -> None:
    policy = _continuous()
    assert verify(policy, ["velocity > 0"], "force > 0.5").verdict == "holds"
    result = verify(policy, ["velocity < 0"], "force > 0.5")
    assert result.verdict == "fails" and result.counterexample is not None
    assert result.counterexample[0] >= -0.85 and result.counterexample[1] < 0
    confirmed = result.confirmed or {}
    minus_one = float.hex(-1.0)
    assert confirmed["python"] == confirmed["c"] == confirmed["interpreter"] == minus_one
    assert "force = 1.0" in explain(policy, (-0.5, 0.01)).answer


@pytest.mark.c_lang
def test_tabular_classifier_is_unbounded() -> None:
    policy = _classifier()
    assert verify(policy, ["area >= 876.9"], "class == malignant").verdict == "holds"
    result = verify(policy, ["radius < 10"], "class == benign")
    assert result.verdict == "fails" and result.counterexample is not None
    assert result.counterexample[1] >= 876.9
    reasons = explain(policy, (12.0, 500.0)).path
    assert [r.holds for r in reasons] == [True, True]
    assert reasons[0].counterfactuals[0].value == 876.9


def test_regression_expectations() -> None:
    inputs = (InputSpec("a"),)
    tree = Split(Compare("<", Var(0), Const(0.0)), Leaf(0, Value(-0.0)), Leaf(1, Value(2.5)))
    policy = Policy(Program(inputs, tree, Outputs("regression"), task_id="toy",
                            task_kind="tabular"))
    assert verify(policy, ["a >= 0"], "value >= 2.5", confirm=False).verdict == "holds"
    assert verify(policy, [], "value > 0", confirm=False).verdict == "fails"


def test_minmax_policy_with_raw_and_scaled_assumptions() -> None:
    from dtcc.ir.program import Features
    from dtcc.tasks import get_task, program_inputs

    task = get_task("MountainCar-v0")
    features = Features("minmax")
    # n(velocity) > 0.5 is velocity > 0 in raw units (the scale is ±0.07).
    tree = Split(Compare(">", Var(1), Const(0.5)), Leaf(0, Action(2)), Leaf(1, Action(0)))
    policy = Policy(Program(program_inputs(task, features), tree,
                            Outputs("discrete", task.actions), features, task_id=task.id))
    assert verify(policy, ["velocity > 0.001"], "action == right",
                  confirm=False).verdict == "holds"
    assert verify(policy, ["velocity > 0.6"], "action == right", confirm=False,
                  scaled=True).verdict == "holds"
    assert verify(policy, ["velocity > 0.4"], "action == right", confirm=False,
                  scaled=True).verdict == "fails"
