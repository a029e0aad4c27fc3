"""The vectorised evaluation equals the reference interpreter on every row."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dtcc.ir import interpret, parse
from dtcc.ir.execute import features
from dtcc.ir.nodes import Tree
from dtcc.ir.program import Features, InputSpec, Outputs, Program
from dtcc.kinds.tabular.vector import leaf_ids, predict, program_leaf_ids
from tests.strategies import trees

SPECIAL = [0.0, -0.0, math.nan, math.inf, -math.inf, 1e-300, 0.5, -2.0, 3.0]
CELLS = st.one_of(st.sampled_from(SPECIAL),
                  st.floats(-10, 10, allow_nan=False).map(lambda v: round(v, 2)))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(trees(n_inputs=4, kind="classes", n_outputs=3, max_leaves=10),
       st.lists(st.lists(CELLS, min_size=4, max_size=4), min_size=1, max_size=40))
def test_leaf_ids_equal_the_interpreter_row_by_row(tree: Tree, rows: list[list[float]]) -> None:
    x = np.array(rows, dtype=np.float64)
    ids = leaf_ids(tree, x)
    assert ids.tolist() == [interpret(tree, row).id for row in rows]


@settings(max_examples=40, deadline=None)
@given(trees(n_inputs=3, kind="regression", max_leaves=6),
       st.lists(st.lists(CELLS, min_size=3, max_size=3), min_size=1, max_size=20))
def test_regression_values_equal_the_interpreter(tree: Tree, rows: list[list[float]]) -> None:
    pred = predict(tree, leaf_ids(tree, np.array(rows, dtype=np.float64)))
    for row, value in zip(rows, pred.tolist(), strict=True):
        output = interpret(tree, row).output
        assert value == output.v  # type: ignore[union-attr]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(CELLS, min_size=2, max_size=2), min_size=1, max_size=30))
def test_minmax_stage_equals_the_reference(rows: list[list[float]]) -> None:
    inputs = (InputSpec("a", low=-1.0, high=3.0), InputSpec("b", low=0.1, high=0.7))
    tree = parse("if x[0] < 0.25 then action(0) else if x[1] > x[0] then action(1) "
                 "else action(2)")
    program = Program(inputs, tree, Outputs("classes", ("p", "q", "r")), Features("minmax"))
    ids = program_leaf_ids(program, np.array(rows, dtype=np.float64))
    assert ids.tolist() == [interpret(tree, features(program, row)).id for row in rows]


def test_no_python_loop_over_rows_needed_for_a_large_table() -> None:
    tree = parse("if x[0] < 0.5 then if x[1] > x[0] then action(1) else action(0) "
                 "else action(2)")
    x = np.random.default_rng(0).random((200_000, 2))
    ids = leaf_ids(tree, x)
    expected = np.where(x[:, 0] < 0.5, np.where(x[:, 1] > x[:, 0], 0, 1), 2)
    assert np.array_equal(ids, expected)
