"""Differential tests (STYLE rule 6): emitted Python and C equal the reference exactly.

Each tree costs one subprocess or one gcc build and is fed ≥ 10 000 observations: random,
on the bounds, on every threshold and one or two ulps either side, NaN, ±inf, ±0.
"""

from __future__ import annotations

import math
import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dtcc.ir import parse
from dtcc.ir.nodes import Learned, Tree
from dtcc.ir.program import Features, InputSpec, Outputs, Program
from dtcc.ir.walk import leaves
from dtcc.policy import LeafStats, Policy
from tests.emit import policies
from tests.emit.harness import expected, first_difference, observations, run_c, run_python
from tests.strategies import trees

N = 10_000
HAND = sorted(policies.ALL)
HYPOTHESIS = settings(max_examples=8, deadline=None, derandomize=True,
                      suppress_health_check=[HealthCheck.too_slow])
INPUTS = tuple(InputSpec(f"x{i}", f"input {i} u{i}", "m", -5.0, 5.0) for i in range(4))

THESIS = {
    # Chapter 3 orthogonal CartPole and an oblique (dot) tree over the scaled inputs.
    "orthogonal": ("if lt(x[2], 0.01) then if gt(x[3], -0.169) then action(1) else action(0) "
                   "else if lt(x[0], -0.5) then leaf else action(1)", "identity"),
    "oblique": ("if lt(dot([0.3, -0.7, 0.92, 0.4]), 0.5) then action(0) else "
                "if gt(dot([-0.1, 0.0, 0.6, 1.0]), 0.25) then action(1) else leaf", "minmax"),
}


def policy_for(tree: Tree, kind: str, features: str = "identity", seed: int = 0) -> Policy:
    """A policy around a random tree; learned leaves get actions in the leaf table."""
    rng = random.Random(seed)
    if kind == "continuous":
        table = tuple((rng.uniform(-1, 1), -0.0, 1e-05) for _ in range(3))
        outputs = Outputs("continuous", table=table)
    elif kind == "regression":
        outputs = Outputs("regression")
    else:
        outputs = Outputs("classes" if kind == "classes" else "discrete",
                          ("left", "stay", "right"))
    learned = {leaf.id: LeafStats(action=rng.randrange(3)) for leaf in leaves(tree)
               if isinstance(leaf.output, Learned)}
    program = Program(inputs=INPUTS, tree=tree, outputs=outputs, features=Features(features),
                      task_id="random")
    return Policy(program=program, leaves=learned)


def thesis_policy(name: str) -> Policy:
    text, features = THESIS[name]
    inputs = policies.CARTPOLE_INPUTS
    program = Program(inputs=inputs, tree=parse(text), features=Features(features),
                      outputs=Outputs("discrete", ("push left", "push right")))
    tree_leaves = leaves(program.tree)
    return Policy(program=program, leaves={leaf.id: LeafStats(action=leaf.id % 2)
                                           for leaf in tree_leaves})


def check_python(policy: Policy, seed: int = 0) -> None:
    rows = observations(policy.program, N, seed)
    problem = first_difference(run_python(policy, rows), expected(policy, rows), rows)
    assert problem is None, problem


def check_c(policy: Policy, seed: int = 0, sanitize: bool = False) -> None:
    rows = observations(policy.program, N, seed)
    problem = first_difference(run_c(policy, rows, sanitize), expected(policy, rows), rows)
    assert problem is None, problem


def test_observations_cover_the_edges() -> None:
    program = thesis_policy("orthogonal").program
    rows = observations(program, N)
    assert len(rows) >= N
    angles = {row[2] for row in rows}
    assert {0.01, math.nextafter(0.01, 1.0), math.nextafter(0.01, -1.0)} <= angles
    assert any(math.isnan(v) for v in angles) and math.inf in angles and -math.inf in angles


@pytest.mark.e2e
@pytest.mark.parametrize("name", HAND)
def test_python_hand_written(name: str) -> None:
    check_python(policies.ALL[name]())


@pytest.mark.e2e
@pytest.mark.c_lang
@pytest.mark.parametrize("name", HAND)
def test_c_hand_written(name: str) -> None:
    check_c(policies.ALL[name]())


@pytest.mark.e2e
@pytest.mark.c_lang
@pytest.mark.parametrize("name", sorted(THESIS))
def test_thesis_trees_python_and_c(name: str) -> None:
    check_python(thesis_policy(name))
    check_c(thesis_policy(name))


@pytest.mark.e2e
@pytest.mark.c_lang
@pytest.mark.parametrize("name", ["three_actions", "continuous"])
def test_c_under_sanitizers(name: str) -> None:
    check_c(policies.ALL[name](), sanitize=True)


KINDS = st.sampled_from([("discrete", "identity"), ("discrete", "minmax"),
                         ("continuous", "identity"), ("regression", "minmax"),
                         ("classes", "identity")])


@st.composite
def random_policies(draw: st.DrawFn) -> Policy:
    kind, features = draw(KINDS)
    tree = draw(trees(n_inputs=4, kind=kind, n_outputs=3, max_leaves=8))
    return policy_for(tree, kind, features, seed=draw(st.integers(0, 1000)))


@pytest.mark.e2e
@settings(HYPOTHESIS, max_examples=16)
@given(random_policies())
def test_python_random_trees(policy: Policy) -> None:
    check_python(policy)


@pytest.mark.e2e
@pytest.mark.c_lang
@HYPOTHESIS
@given(random_policies())
def test_c_random_trees(policy: Policy) -> None:
    check_c(policy)


@pytest.mark.e2e
@pytest.mark.c_lang
@pytest.mark.parametrize("target", ["python", "c"])
def test_harness_catches_a_one_ulp_threshold_change(target: str) -> None:
    """The comparison can fail: nudge one threshold by one ulp in the emitted text."""
    from dtcc.emit import render
    from dtcc.ir.printers import format_float

    policy = thesis_policy("orthogonal")
    files = render(policy, target)
    nudged = format_float(math.nextafter(0.01, 1.0))
    source, code = ("policy.py", "if pole_angle < 0.01:") if target == "python" else (
        "policy.c", "if (pole_angle < 0.01)")
    assert files[source].count(code) == 1
    files[source] = files[source].replace(code, code.replace("0.01", nudged))
    rows = observations(policy.program, N)
    run = run_python if target == "python" else run_c
    got = run(policy, rows, files=files)
    problem = first_difference(got, expected(policy, rows), rows)
    assert problem is not None and "0.01" in problem
