"""The policy DSL parser: what each construct becomes in the IR."""

from __future__ import annotations

import pytest

from dtcc.errors import IRError
from dtcc.ir import (
    Action,
    BinOp,
    Call,
    Compare,
    Const,
    Leaf,
    Learned,
    Neg,
    Signature,
    Slot,
    Split,
    Value,
    Var,
    parse,
    parse_expr,
)

X0, X1, X2, X3 = Var(0), Var(1), Var(2), Var(3)
CART = Signature(("cart_position", "cart_velocity", "pole_angle", "pole_velocity"),
                 "discrete", 2)


def learned(i: int) -> Leaf:
    return Leaf(i, Learned())


def test_thesis_orthogonal_phenotype() -> None:
    text = "if lt(x[2], 0.01) then leaf else if gt(x[3], -0.836) then leaf else leaf"
    assert parse(text) == Split(
        Compare("<", X2, Const(0.01)),
        learned(0),
        Split(Compare(">", X3, Const(-0.836)), learned(1), learned(2)),
    )


def test_thesis_oblique_phenotype_lowers_dot() -> None:
    text = "if lt(dot([0.5, -0.25, 0.001, 1]), -0.169) then leaf else leaf"
    products = [BinOp("*", Const(w), Var(i)) for i, w in enumerate([0.5, -0.25, 0.001, 1.0])]
    total = BinOp("+", BinOp("+", BinOp("+", products[0], products[1]), products[2]),
                  products[3])
    assert parse(text) == Split(Compare("<", total, Const(-0.169)), learned(0), learned(1))
    assert parse(text, CART) == parse(text)


@pytest.mark.parametrize(
    ("prefix", "infix"),
    [("lt", "<"), ("gt", ">"), ("le", "<="), ("ge", ">="), ("eq", "=="), ("ne", "!=")],
)
def test_prefix_forms_equal_infix(prefix: str, infix: str) -> None:
    by_prefix = parse(f"if {prefix}(x[0] + 1, -2.5) then leaf else action(1)")
    by_infix = parse(f"if x[0] + 1 {infix} -2.5 then leaf else action(1)")
    assert by_prefix == by_infix
    assert isinstance(by_prefix, Split)
    assert by_prefix.test.op == infix
    assert by_prefix.test.left == BinOp("+", X0, Const(1.0))
    assert by_prefix.test.right == Const(-2.5)


def test_dot_single_weight_and_expression_weights() -> None:
    assert parse_expr("dot([2])") == BinOp("*", Const(2.0), X0)
    assert parse_expr("dot([x[1], -x[0]])") == BinOp(
        "+", BinOp("*", X1, X0), BinOp("*", Neg(X0), X1)
    )


def test_dot_needs_one_weight_per_task_input() -> None:
    assert parse("if dot([1, 2, 3, 4, 5, 6]) < 0 then leaf else leaf")  # no task: any n
    with pytest.raises(IRError) as err:
        parse("if dot([1, 2, 3]) < 0 then leaf else leaf", CART)
    assert str(err.value) == (
        '1:4: dot has 3 weights but the task has 4 inputs near "if ^dot([1, 2, 3]) < 0 then …"'
    )


@pytest.mark.parametrize(
    ("text", "expr"),
    [
        ("-0.169", Const(-0.169)),
        ("-7", Const(-7.0)),
        ("-x[0]", Neg(X0)),
        ("-(x[0])", Neg(X0)),
        ("-(0.5)", Neg(Const(0.5))),
        ("- 0.5", Neg(Const(0.5))),
        ("--0.5", Neg(Const(-0.5))),
        ("-abs(x[1])", Neg(Call("abs", (X1,)))),
        ("x[0] - 0.5", BinOp("-", X0, Const(0.5))),
        ("x[0]-0.5", BinOp("-", X0, Const(0.5))),
        ("x[0] -0.5", BinOp("-", X0, Const(0.5))),
        ("x[0] - -0.5", BinOp("-", X0, Const(-0.5))),
        ("x[0] - - 0.5", BinOp("-", X0, Neg(Const(0.5)))),
        ("-0.5 * x[0]", BinOp("*", Const(-0.5), X0)),
        ("-x[0] * x[1]", BinOp("*", Neg(X0), X1)),
        ("2 * -x[0]", BinOp("*", Const(2.0), Neg(X0))),
        ("-(x[0] + 1)", Neg(BinOp("+", X0, Const(1.0)))),
    ],
)
def test_signed_literal_versus_negation(text: str, expr: object) -> None:
    assert parse_expr(text) == expr


def test_negative_zero_literal_keeps_its_sign() -> None:
    const = parse_expr("-0.0")
    assert isinstance(const, Const) and str(const.value) == "-0.0"


@pytest.mark.parametrize(
    ("text", "expr"),
    [
        ("1 + 2 * 3", BinOp("+", Const(1), BinOp("*", Const(2), Const(3)))),
        ("1 * 2 + 3", BinOp("+", BinOp("*", Const(1), Const(2)), Const(3))),
        ("1 - 2 - 3", BinOp("-", BinOp("-", Const(1), Const(2)), Const(3))),
        ("8 / 4 / 2", BinOp("/", BinOp("/", Const(8), Const(4)), Const(2))),
        ("1 - (2 - 3)", BinOp("-", Const(1), BinOp("-", Const(2), Const(3)))),
        ("(1 + 2) * 3", BinOp("*", BinOp("+", Const(1), Const(2)), Const(3))),
        ("min(x[0], max(x[1], 2))", Call("min", (X0, Call("max", (X1, Const(2)))))),
        ("abs(x[2] / -3)", Call("abs", (BinOp("/", X2, Const(-3.0)),))),
    ],
)
def test_precedence_associativity_and_calls(text: str, expr: object) -> None:
    assert parse_expr(text) == expr


@pytest.mark.parametrize(
    ("text", "value"),
    [("1", 1.0), ("1.5", 1.5), (".5", 0.5), ("1.", 1.0), ("1e3", 1000.0),
     ("1.5E-3", 0.0015), ("-2e-2", -0.02), ("007", 7.0), ("0.1", 0.1)],
)
def test_number_forms(text: str, value: float) -> None:
    assert parse_expr(text) == Const(value)


def test_leaf_outputs_and_preorder_ids() -> None:
    text = """
        if x[0] < 1 then
            if x[1] < 2 then action(3) else slot(2)
        else
            if x[2] < 3 then value(-1.5) else (value(2))
    """
    tree = parse(text)
    assert tree == Split(
        Compare("<", X0, Const(1)),
        Split(Compare("<", X1, Const(2)), Leaf(0, Action(3)), Leaf(1, Slot(2))),
        Split(Compare("<", X2, Const(3)), Leaf(2, Value(-1.5)), Leaf(3, Value(2.0))),
    )


def test_parentheses_around_trees_and_conditions() -> None:
    plain = parse("if x[0] < 1 then leaf else action(1)")
    assert parse("((if (x[0] < 1) then (leaf) else ((action(1)))))") == plain
    assert parse("if ((x[0]) < (1)) then leaf else action(1)") == plain
    assert parse("if (lt(x[0], 1)) then leaf else action(1)") == plain


def test_whitespace_and_newlines_are_free() -> None:
    compact = parse("if x[0]<1 then leaf else if lt(x[1],-2)then action(0)else leaf")
    spread = parse("\n\tif  x [ 0 ]\n<\t1\r\nthen leaf\nelse\n  if lt( x[1] ,\n -2 )\n"
                   "then\naction( 0 )\nelse leaf\n\n")
    assert compact == spread


def test_task_names_resolve_to_indices() -> None:
    text = "if pole_angle + cart_velocity * 0.5 > x[0] then action(1) else leaf"
    assert parse(text, CART) == Split(
        Compare(">", BinOp("+", X2, BinOp("*", X1, Const(0.5))), X0),
        Leaf(0, Action(1)),
        learned(1),
    )


def test_names_that_start_with_keywords_are_names() -> None:
    task = Signature(("iffy", "leafy", "x", "dotted", "min_speed"), "discrete", 2)
    expr = parse_expr("iffy + leafy + x + dotted + min_speed + x[0]", task)
    assert expr == parse_expr("x[0] + x[1] + x[2] + x[3] + x[4] + x[0]")


def test_names_need_a_task() -> None:
    with pytest.raises(IRError, match="unknown variable 'pole_angle' \\(no task given"):
        parse("if pole_angle < 0 then leaf else leaf")


def test_parse_expr_rejects_trees_and_parse_rejects_expressions() -> None:
    with pytest.raises(IRError):
        parse_expr("leaf")
    with pytest.raises(IRError):
        parse("x[0] + 1")


def test_parse_with_task_typechecks() -> None:
    continuous = Signature(("a", "b"), "continuous", 3)
    assert parse("if a < b then slot(2) else leaf", continuous)
    with pytest.raises(IRError, match="^1:20: slot\\(3\\) is out of range"):
        parse("if a < b then slot(3) else leaf", continuous)
    with pytest.raises(IRError, match="^1:15: leaf does not fit a regression task"):
        parse("if a < b then leaf else value(1)", Signature(("a", "b"), "regression"))
