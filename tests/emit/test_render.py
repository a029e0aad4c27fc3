"""render(): the registry, identifier checks, learned leaves, and well-formed output."""

from __future__ import annotations

import ast
import dataclasses

import pytest

from dtcc.emit import TARGETS, render, resolve
from dtcc.emit.names import c_string
from dtcc.errors import DtccError
from dtcc.ir.nodes import Action, BinOp, Compare, Const, Leaf, Learned, Slot, Split, Var
from dtcc.ir.program import Features, InputSpec, Outputs, Program
from dtcc.ir.walk import number_leaves
from dtcc.policy import LeafStats, Policy
from tests.emit import policies


def with_inputs(policy: Policy, *names: str) -> Policy:
    inputs = tuple(dataclasses.replace(spec, name=name)
                   for spec, name in zip(policy.program.inputs, names, strict=False))
    inputs += policy.program.inputs[len(names):]
    return dataclasses.replace(policy, program=dataclasses.replace(policy.program, inputs=inputs))


def test_registry_lists_the_three_targets() -> None:
    assert sorted(TARGETS) == ["c", "markdown", "python"]


def test_unknown_target_lists_known_ones() -> None:
    with pytest.raises(DtccError, match=r"unknown target 'java' \(known: python, c, markdown\)"):
        render(policies.cartpole(), "java")


@pytest.mark.parametrize("target", ["python", "c", "markdown"])
def test_file_names_follow_the_name(target: str) -> None:
    files = render(policies.cartpole(), target, name="pilot")
    assert sorted(files) == {"python": ["pilot.py"], "c": ["pilot.c", "pilot.h"],
                             "markdown": ["pilot.md"]}[target]


@pytest.mark.parametrize(("target", "name"), [
    ("python", "class"), ("python", "1policy"), ("python", "my-policy"), ("python", "act"),
    ("python", "__init__"), ("python", "collections"), ("c", "int"), ("c", "_policy"),
    ("c", "policy name"), ("c", "while"), ("markdown", "a/b"),
])
def test_bad_names_are_refused(target: str, name: str) -> None:
    with pytest.raises(DtccError, match="--name"):
        render(policies.cartpole(), target, name=name)


@pytest.mark.parametrize(("target", "input_name"), [
    ("python", "lambda"), ("python", "float"), ("python", "observation"), ("python", "len"),
    ("c", "double"), ("c", "obs"), ("c", "NAN"), ("c", "_angle"), ("c", "fabs"),
    ("c", "POLICY_N_INPUTS"), ("c", "policy_act"), ("c", "policy_ACTION_NAMES"),
])
def test_bad_input_names_that_reach_code_are_refused(target: str, input_name: str) -> None:
    policy = with_inputs(policies.cartpole(), "cart_position", "cart_velocity", input_name)
    with pytest.raises(DtccError, match=r"task\.inputs\[2\]\.name"):
        render(policy, target)


def test_unused_input_names_do_not_reach_code() -> None:
    policy = with_inputs(policies.cartpole(), "float")  # x[0] is not read by the tree
    assert "float = " not in render(policy, "python")["policy.py"]


def test_learned_leaf_without_action_is_refused() -> None:
    policy = policies.cartpole()
    policy = dataclasses.replace(policy, leaves={**policy.leaves, 0: LeafStats()})
    with pytest.raises(DtccError, match="leaves.0"):
        render(policy, "python")


def test_learned_leaves_take_the_table_action() -> None:
    program = resolve(policies.cartpole())
    assert isinstance(program.tree, Split) and isinstance(program.tree.then, Split)
    assert program.tree.then.then == Leaf(0, Action(1))
    continuous = resolve(policies.continuous())
    assert isinstance(continuous.tree, Split) and isinstance(continuous.tree.other, Split)
    assert continuous.tree.other.then == Leaf(1, Slot(2))


def test_learned_action_out_of_range_is_refused() -> None:
    policy = dataclasses.replace(policies.cartpole(), leaves={0: LeafStats(action=7)})
    with pytest.raises(DtccError, match="out of range"):
        render(policy, "c")


@pytest.mark.parametrize("bounds", [(-float("inf"), 1.0), (2.0, 2.0)])
def test_minmax_needs_finite_distinct_bounds(bounds: tuple[float, float]) -> None:
    policy = policies.oblique()
    inputs = (InputSpec("a", low=bounds[0], high=bounds[1]), *policy.program.inputs[1:])
    program = dataclasses.replace(policy.program, inputs=inputs)
    with pytest.raises(DtccError, match="min-max"):
        render(dataclasses.replace(policy, program=program), "python")


def test_unknown_feature_stage_is_refused() -> None:
    policy = policies.cartpole()
    program = dataclasses.replace(policy.program, features=Features("vision"))
    with pytest.raises(DtccError, match="vision"):
        render(dataclasses.replace(policy, program=program), "c")


@pytest.mark.parametrize("name", sorted(policies.ALL))
def test_python_parses_and_compiles(name: str) -> None:
    text = render(policies.ALL[name](), "python")["policy.py"]
    tree = ast.parse(text)
    imported = {getattr(node, "module", None) or alias.name for node in ast.walk(tree)
                if isinstance(node, ast.Import | ast.ImportFrom) for alias in node.names}
    assert imported <= {"math", "sys", "collections.abc"}, imported
    compile(text, "policy.py", "exec")


def test_math_is_imported_only_for_division() -> None:
    assert "import math" not in render(policies.cartpole(), "python")["policy.py"]
    assert "import math" in render(policies.three_actions(), "python")["policy.py"]
    assert "_div(position, velocity)" in render(policies.three_actions(), "python")["policy.py"]


def test_c_includes_math_only_for_fabs() -> None:
    assert "<math.h>" not in render(policies.cartpole(), "c")["policy.c"]
    source = render(policies.three_actions(), "c")["policy.c"]
    assert "#include <math.h>" in source and "fabs(velocity)" in source
    assert "dtcc_max(position, -0.0)" in source and "fmax(" not in source


def _module(policy: Policy) -> dict[str, object]:
    namespace: dict[str, object] = {}
    exec(compile(render(policy, "python")["policy.py"], "policy.py", "exec"), namespace)
    return namespace


def test_python_checks_the_length() -> None:
    act = _module(policies.cartpole())["act"]
    with pytest.raises(ValueError, match="expected 4 inputs"):
        act([0.0, 0.0])  # type: ignore[operator]


def test_python_outputs_by_kind() -> None:
    assert _module(policies.continuous())["act"]([0.0, 0.5]) == (1.0, 0.5)  # type: ignore[operator]
    value = _module(policies.regression())["act"]([10.0, -1.0])  # type: ignore[operator]
    assert value == 0.1 + 0.2 and isinstance(value, float)
    assert _module(policies.cartpole())["ACTIONS"] == ("push left", "push right")


def test_tree_reading_no_input_voids_obs_in_c() -> None:
    program = Program(inputs=(InputSpec("a"),), tree=Leaf(0, Action(0)),
                      outputs=Outputs("discrete", ("only",)))
    source = render(Policy(program=program), "c")["policy.c"]
    assert "(void)obs;" in source and "return 0; /* only */" in source


def test_scaled_names_avoid_collisions() -> None:
    inputs = (InputSpec("a", low=0.0, high=2.0), InputSpec("a_scaled", low=0.0, high=4.0))
    tree = Split(Compare("<", BinOp("+", Var(0), Var(1)), Const(1.0)),
                 Leaf(0, Action(0)), Leaf(1, Action(1)))
    program = Program(inputs=inputs, tree=tree, outputs=Outputs("discrete", ("n", "y")),
                      features=Features("minmax"))
    text = render(Policy(program=program), "python")["policy.py"]
    assert "a_scaled_2 = (a - 0.0) / 2.0" in text and "a_scaled_scaled = " in text
    assert "if a_scaled_2 + a_scaled_scaled < 1.0:" in text


def test_c_strings_escape_quotes_and_non_ascii() -> None:
    assert c_string('say "hi"\\?') == '"say \\"hi\\"\\\\\\?"'
    assert c_string("θ") == '"\\316\\270"'


def test_unresolved_learned_leaf_in_policy_without_table() -> None:
    program = Program(inputs=(InputSpec("a"),), tree=Leaf(0, Learned()),
                      outputs=Outputs("discrete", ("x",)))
    with pytest.raises(DtccError, match="unresolved"):
        render(Policy(program=program), "markdown")


def test_python_lays_trees_deeper_than_its_indentation_limit_over_helpers() -> None:
    tree: Leaf | Split = Leaf(0, Action(0))
    for _ in range(100):
        tree = Split(Compare("<", Var(0), Const(0.0)), tree, Leaf(0, Action(1)))
    program = Program(inputs=(InputSpec("a"),), tree=number_leaves(tree),
                      outputs=Outputs("discrete", ("n", "y")))
    text = render(Policy(program=program), "python")["policy.py"]
    assert "def _subtree_0(a: float) -> int:" in text and text.count("if a < 0.0:") == 100
    compile(text, "policy.py", "exec")  # within CPython's 100 indentation levels
    assert render(Policy(program=program), "c")["policy.c"].count("if (a < 0.0) {") == 100
