"""The feature-stage registry: one object per stage, consulted by reference, trainer, emitters."""

from __future__ import annotations

import dataclasses
import math
import random
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
import pytest

from dtcc.emit import render
from dtcc.errors import DtccError
from dtcc.ir.execute import features
from dtcc.ir.features import (
    STAGES,
    Bounded,
    Floats,
    ObservationMap,
    StageCode,
    register,
    stage_for,
)
from dtcc.ir.nodes import Action, BinOp, Compare, Const, Leaf, Split, Var
from dtcc.ir.program import Features, InputSpec, Outputs, Program
from dtcc.policy import Policy
from tests.emit.harness import expected, run_c, run_python


@dataclasses.dataclass(frozen=True)
class Doubled:
    """A stage no emitter knows of: each tree input is ``x * 2.0 + 1.0``."""

    name: str = "doubled_for_test"
    uses_scales: bool = False

    def check(self, inputs: Sequence[Bounded], params: Any = None) -> None:
        """Any input."""

    def vector(self, inputs: Sequence[Bounded], raw: Floats, params: Any = None) -> Floats:
        """Rows at once."""
        result: Floats = raw * 2.0 + 1.0
        return result

    def scalar(self, inputs: Sequence[Bounded], params: Any = None) -> ObservationMap:
        """One observation."""
        return lambda obs: tuple(x * 2.0 + 1.0 for x in obs)

    def code(self, inputs: Sequence[Bounded], params: Any = None) -> StageCode:
        """``x * 2.0 + 1.0`` per input."""
        return StageCode(tuple(BinOp("+", BinOp("*", Var(i), Const(2.0)), Const(1.0))
                               for i in range(len(inputs))),
                         suffix="doubled", comment="2x + 1", symbol="d({})",
                         rules_heading="Rules (each name is 2x + 1):",
                         sheet_note="The tree reads d(v) = 2v + 1.")

    def sheet(self, tree: Any, task_id: str, params: Any = None) -> tuple[str, ...]:
        """No section of its own on the rule sheet."""
        return ()


@pytest.fixture
def doubled() -> Iterator[str]:
    stage = register(Doubled())
    yield stage.name
    del STAGES[stage.name]


def _policy(kind: str, inputs: tuple[InputSpec, ...]) -> Policy:
    tree = Split(Compare("<", Var(0), Const(0.5)), Leaf(0, Action(0)),
                 Split(Compare(">=", BinOp("-", Var(1), Var(0)), Const(0.25)),
                       Leaf(1, Action(1)), Leaf(2, Action(0))))
    program = Program(inputs=inputs, tree=tree, outputs=Outputs("discrete", ("a", "b")),
                      features=Features(kind), task_id="Toy-v0")
    return Policy(program=program)


INPUTS = (InputSpec("p", "position p", "m", -2.0, 2.0), InputSpec("q", "speed q", "", -1.0, 3.0))


def test_todays_stages_are_registered_and_unknown_names_listed() -> None:
    assert {"identity", "minmax"} <= set(STAGES)
    with pytest.raises(DtccError, match=r"unknown feature stage 'sonar' \(known: .*minmax"):
        stage_for("sonar")


def test_a_new_stage_needs_no_emitter_change(doubled: str) -> None:
    policy = _policy(doubled, INPUTS)
    rng = random.Random(3)
    rows = [(rng.uniform(-2, 2), rng.uniform(-1, 3)) for _ in range(300)]
    rows += [(-0.25, 0.0), (math.nan, 1.0), (math.inf, -math.inf)]
    want = expected(policy, rows)
    assert len(set(want)) == 2  # both actions are reached
    assert run_python(policy, rows) == want
    assert run_c(policy, rows) == want
    sheet = render(policy, "markdown")["policy.md"]
    assert "The tree reads d(v) = 2v + 1." in sheet
    assert "IF position p < −0.25 m THEN" in sheet  # 2p + 1 < 0.5 solved in raw units
    assert "d(q) − d(p) ≥ 0.25 ⇔ p ≤ −0.125 + q (raw units)" in sheet
    assert "p_doubled = p * 2.0 + 1.0" in render(policy, "python")["policy.py"]


def test_minmax_vector_and_scalar_faces_agree() -> None:
    stage = stage_for("minmax", INPUTS)
    rng = np.random.default_rng(0)
    raw = rng.uniform(-5, 5, size=(200, 2))
    raw[0] = (math.inf, math.nan)
    batch = stage.vector(INPUTS, raw)
    one = stage.scalar(INPUTS)
    for row, got in zip(raw, batch, strict=True):
        assert str(tuple(map(float, got))) == str(one(tuple(map(float, row))))


@pytest.mark.parametrize("bounds", [(-1e308, 1e308), (-math.inf, 1.0), (1.0, 1.0)])
def test_reference_and_emitters_refuse_the_same_minmax_bounds(
        bounds: tuple[float, float]) -> None:
    inputs = (InputSpec("p", low=bounds[0], high=bounds[1]), INPUTS[1])
    policy = _policy("minmax", inputs)
    with pytest.raises(DtccError, match="finite span") as reference:
        features(policy.program, (0.0, 0.0))
    for target in ("python", "c", "markdown"):
        with pytest.raises(DtccError) as emitted:
            render(policy, target)
        assert str(emitted.value) == str(reference.value)
    assert reference.value.where == "task.inputs.p"
