"""Tabular models: ``NAME_predict`` in C and Python, class counts on the rule sheet, and the
same differential check against the interpreter as every policy."""

from __future__ import annotations

import ast
import dataclasses
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.emit import render
from dtcc.errors import DtccError
from dtcc.ir.nodes import Tree
from dtcc.ir.program import Features, InputSpec, Outputs, Program
from dtcc.policy import Policy
from tests.emit import policies
from tests.emit.harness import run_python
from tests.emit.test_e2e import HYPOTHESIS, check_c, check_python
from tests.strategies import trees

INPUTS = tuple(InputSpec(f"f{i}", f"feature {i}", "", -1.0 - i, 2.0 + i) for i in range(4))


def test_c_interface_is_a_predict_function_over_x() -> None:
    files = render(policies.tabular(), "c")
    assert "int policy_predict(const double x[POLICY_N_INPUTS]);" in files["policy.h"]
    assert "#define POLICY_N_CLASSES 2" in files["policy.h"]
    assert "policy_CLASS_NAMES[POLICY_N_CLASSES]" in files["policy.c"]
    assert "const double worst_radius = x[0];" in files["policy.c"]
    assert "policy_act" not in files["policy.h"] + files["policy.c"]


def test_python_module_has_predict_and_act() -> None:
    text = render(policies.tabular(), "python")["policy.py"]
    tree = ast.parse(text)
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert "predict" in functions and "act = predict" in text
    assert run_python(policies.tabular(), [(10.0, 20.0, 0.2), (30.0, 0.0, 0.0)]) == ["1", "1"]


def test_rule_sheet_shows_training_class_counts_per_leaf() -> None:
    text = render(policies.tabular(), "markdown")["policy.md"]
    rules = re.findall(r"^\d+\. .*$", text, flags=re.MULTILINE)
    assert rules[0].endswith("— 12 training rows (2.637 %): benign 3, malignant 9")
    assert rules[2].endswith("— 148 training rows (32.53 %): benign 3, malignant 145")
    assert "| test accuracy | 0.9211 |" in text and "| test rows | 114 |" in text


def test_an_input_named_like_the_argument_is_refused_in_c() -> None:
    policy = policies.tabular()
    inputs = (dataclasses.replace(policy.program.inputs[0], name="x"),
              *policy.program.inputs[1:])
    bad = dataclasses.replace(policy, program=dataclasses.replace(policy.program, inputs=inputs))
    with pytest.raises(DtccError, match=r"task\.inputs\[0\]\.name"):
        render(bad, "c")


def tabular_policy(tree: Tree, kind: str) -> Policy:
    outputs = Outputs("regression") if kind == "regression" else Outputs(
        "classes", ("low", "mid", "high"))
    program = Program(inputs=INPUTS, tree=tree, outputs=outputs, features=Features("minmax"),
                      task_id="table:target", task_kind="tabular")
    return Policy(program=program)


@st.composite
def tabular_policies(draw: st.DrawFn) -> Policy:
    kind = draw(st.sampled_from(["classes", "regression"]))
    return tabular_policy(draw(trees(n_inputs=4, kind=kind, n_outputs=3, max_leaves=8)), kind)


@pytest.mark.e2e
@pytest.mark.c_lang
@settings(HYPOTHESIS, max_examples=6)
@given(tabular_policies())
def test_random_tabular_models_python_and_c(policy: Policy) -> None:
    check_python(policy)
    check_c(policy)
