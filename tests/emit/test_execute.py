"""dtcc.ir.execute: the program-level reference (feature stage, tree, output decoding)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.emit import resolve
from dtcc.errors import DtccError
from dtcc.ir.execute import act, features
from dtcc.ir.interpret import interpret
from dtcc.ir.nodes import Action, Leaf, Learned, Value
from dtcc.ir.program import Features, InputSpec, Outputs, Program
from tests.emit import policies
from tests.strategies import observations


def test_minmax_is_x_minus_low_over_high_minus_low() -> None:
    program = resolve(policies.oblique())
    x = (0.1, -0.2, 0.3, 7.0)
    got = features(program, x)
    want = tuple((v - s.low) / (s.high - s.low) for v, s in zip(x, program.inputs, strict=True))
    assert got == want


def test_identity_converts_to_float() -> None:
    program = resolve(policies.cartpole())
    assert features(program, [1, 2, 3, 4]) == (1.0, 2.0, 3.0, 4.0)
    assert all(isinstance(v, float) for v in features(program, [1, 2, 3, 4]))


@settings(max_examples=200, deadline=None)
@given(observations(4))
def test_act_is_interpret_plus_decoding(obs: tuple[float, ...]) -> None:
    program = resolve(policies.cartpole())
    leaf = interpret(program.tree, features(program, obs))
    assert isinstance(leaf.output, Action)
    assert act(program, obs) == leaf.output.k


def test_continuous_and_regression_decoding() -> None:
    assert act(resolve(policies.continuous()), (0.0, 0.01)) == (1.0, 0.5)
    assert act(resolve(policies.continuous()), (-1.0, -0.01)) == (0.25, -0.0)
    value = act(resolve(policies.regression()), (0.0, 0.0))
    assert value == 1.5 and isinstance(value, float)


def test_nan_takes_the_else_branch() -> None:
    assert act(resolve(policies.cartpole()), (0.0, 0.0, math.nan, 0.0)) == 1
    assert act(resolve(policies.cartpole()), (0.0, 0.0, 0.0, math.nan)) == 0


def test_wrong_length_and_unresolved_leaves_raise() -> None:
    program = resolve(policies.cartpole())
    with pytest.raises(DtccError, match="expected 4 inputs, got 2"):
        act(program, (0.0, 0.0))
    with pytest.raises(DtccError, match="unresolved"):
        act(policies.cartpole().program, (0.0, 0.0, 0.0, 0.0))


def test_output_of_the_wrong_kind_raises() -> None:
    program = Program(inputs=(InputSpec("a"),), tree=Leaf(0, Value(1.0)),
                      outputs=Outputs("discrete", ("x",)))
    with pytest.raises(DtccError, match="does not fit a discrete program"):
        act(program, (0.0,))


def test_minmax_without_bounds_and_unknown_stage_raise() -> None:
    tree = Leaf(0, Action(0))
    unbounded = Program(inputs=(InputSpec("a"),), tree=tree, features=Features("minmax"),
                        outputs=Outputs("discrete", ("x",)))
    with pytest.raises(DtccError, match="finite bounds"):
        act(unbounded, (0.0,))
    vision = Program(inputs=(InputSpec("a"),), tree=Leaf(0, Learned()),
                     features=Features("vision"), outputs=Outputs("discrete", ("x",)))
    with pytest.raises(DtccError, match="vision"):
        features(vision, (0.0,))


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e6, max_value=1e6))
def test_minmax_uses_ieee_division(x: float) -> None:
    program = Program(inputs=(InputSpec("a", low=-1.0, high=3.0),), tree=Leaf(0, Action(0)),
                      features=Features("minmax"), outputs=Outputs("discrete", ("x",)))
    assert features(program, (x,)) == ((x - -1.0) / 4.0,)
