"""IR back to DSL text: canonical spelling and the parse → print → parse round trip."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.ir import (
    Action,
    BinOp,
    Call,
    Compare,
    Const,
    Expr,
    Leaf,
    Learned,
    Neg,
    Signature,
    Slot,
    Split,
    Tree,
    Value,
    Var,
    parse,
    parse_expr,
    to_text,
)
from dtcc.ir.text import expr_to_text
from tests.strategies import exprs, trees

X0, X1 = Var(0), Var(1)


def test_canonical_one_line_form() -> None:
    tree = Split(Compare("<", X0, Const(0.5)), Leaf(0, Learned()), Leaf(1, Action(1)))
    assert to_text(tree) == "if x[0] < 0.5 then leaf else action(1)"


def test_every_output_spelling() -> None:
    tree = Split(Compare(">=", X0, Const(-2.0)),
                 Split(Compare("!=", X1, Const(3.0)), Leaf(0, Slot(2)), Leaf(1, Value(-0.25))),
                 Leaf(2, Value(3.0)))
    assert to_text(tree) == (
        "if x[0] >= -2.0 then if x[1] != 3.0 then slot(2) else value(-0.25) else value(3.0)"
    )


@pytest.mark.parametrize(
    ("expr", "text"),
    [
        (Neg(Const(0.5)), "-(0.5)"),
        (Const(-0.5), "-0.5"),
        (Neg(Const(-0.5)), "-(-0.5)"),
        (Neg(Neg(X0)), "-(-x[0])"),
        (Neg(X0), "-x[0]"),
        (Neg(Call("abs", (X0,))), "-abs(x[0])"),
        (Neg(BinOp("+", X0, X1)), "-(x[0] + x[1])"),
        (BinOp("-", X0, Const(-0.5)), "x[0] - -0.5"),
        (BinOp("-", X0, Neg(Const(0.5))), "x[0] - -(0.5)"),
        (BinOp("-", X0, BinOp("-", X1, Const(1.0))), "x[0] - (x[1] - 1.0)"),
        (BinOp("-", BinOp("-", X0, X1), Const(1.0)), "x[0] - x[1] - 1.0"),
        (BinOp("*", BinOp("+", X0, X1), Const(2.0)), "(x[0] + x[1]) * 2.0"),
        (BinOp("/", X0, BinOp("*", X1, X1)), "x[0] / (x[1] * x[1])"),
        (Call("min", (X0, Call("max", (X1, Const(0.0))))), "min(x[0], max(x[1], 0.0))"),
        (Const(0.1 + 0.2), "0.30000000000000004"),
        (Const(1e-300), "1e-300"),
    ],
)
def test_expression_spelling(expr: Expr, text: str) -> None:
    assert expr_to_text(expr) == text
    assert parse_expr(text) == expr


def test_negative_zero_survives_as_a_constant() -> None:
    for expr in (Const(-0.0), Neg(Const(0.0)), Neg(Const(-0.0))):
        back = parse_expr(expr_to_text(expr))
        assert back == expr and type(back) is type(expr)
    const = parse_expr(expr_to_text(Const(-0.0)))
    assert isinstance(const, Const) and math.copysign(1.0, const.value) == -1.0


def test_neg_const_reparses_as_neg_not_as_literal() -> None:
    tree = Split(Compare("<", Neg(Const(0.5)), Const(-0.5)), Leaf(0, Learned()),
                 Leaf(1, Learned()))
    back = parse(to_text(tree))
    assert isinstance(back, Split)
    assert back.test.left == Neg(Const(0.5)) and back.test.right == Const(-0.5)


def test_indented_form_keeps_else_if_chains_flat() -> None:
    tree = parse("if x[0] < 1 then if x[1] > 2 then action(0) else leaf "
                 "else if x[1] < 3 then slot(1) else leaf")
    assert to_text(tree, indent=True) == (
        "if x[0] < 1.0 then\n"
        "    if x[1] > 2.0 then\n"
        "        action(0)\n"
        "    else\n"
        "        leaf\n"
        "else if x[1] < 3.0 then\n"
        "    slot(1)\n"
        "else\n"
        "    leaf"
    )


def test_names_print_and_read_back_with_the_task() -> None:
    task = Signature(("speed", "if", "2fast"), "discrete", 2)
    tree = parse("if speed + x[1] < x[2] then action(1) else leaf", task)
    text = to_text(tree, names=task.input_names)
    assert text == "if speed + x[1] < x[2] then action(1) else leaf"  # keywords stay x[i]
    assert parse(text, task) == tree


@settings(max_examples=300, deadline=None)
@given(trees(n_inputs=4, kind="discrete", n_outputs=3))
def test_round_trip_discrete(tree: Tree) -> None:
    assert parse(to_text(tree)) == tree
    assert parse(to_text(tree, indent=True)) == tree


@settings(max_examples=100, deadline=None)
@given(st.one_of([trees(n_inputs=3, kind=kind, n_outputs=4)
                  for kind in ("classes", "continuous", "regression")]))
def test_round_trip_other_output_kinds(tree: Tree) -> None:
    assert parse(to_text(tree)) == tree


FLOATS = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(st.one_of(exprs(n_inputs=3), FLOATS.map(Const), FLOATS.map(lambda v: Neg(Const(v)))))
def test_expression_round_trip_any_double(expr: Expr) -> None:
    back = parse_expr(expr_to_text(expr))
    assert back == expr
    if isinstance(expr, Const):
        assert isinstance(back, Const)
        assert math.copysign(1.0, back.value) == math.copysign(1.0, expr.value)
