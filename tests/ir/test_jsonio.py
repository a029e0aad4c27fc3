"""The JSON form of the IR: exact shape, exact floats, and located validation errors."""

from __future__ import annotations

import json
import math
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.errors import IRError
from dtcc.ir import (
    BinOp,
    Const,
    Expr,
    Neg,
    Tree,
    Var,
    expr_from_json,
    expr_to_json,
    from_json,
    parse,
    to_json,
)
from tests.strategies import exprs, trees

EXAMPLE = "if x[0] < 0.5 then leaf else action(1)"
EXAMPLE_JSON = {
    "if": {"op": "<", "args": [{"var": 0}, {"const": 0.5}]},
    "then": {"leaf": 0, "output": {"learned": None}},
    "else": {"leaf": 1, "output": {"action": 1}},
}


def test_documented_example_shape() -> None:
    assert to_json(parse(EXAMPLE)) == EXAMPLE_JSON
    assert from_json(EXAMPLE_JSON) == parse(EXAMPLE)


def test_every_node_kind_shape() -> None:
    tree = parse("if -x[1] * 2 >= min(abs(x[0]), max(x[2], -(3))) / -1.5 then slot(2) "
                 "else value(-0.25)")
    assert to_json(tree) == {
        "if": {"op": ">=", "args": [
            {"op": "*", "args": [{"op": "neg", "args": [{"var": 1}]}, {"const": 2.0}]},
            {"op": "/", "args": [
                {"call": "min", "args": [
                    {"call": "abs", "args": [{"var": 0}]},
                    {"call": "max", "args": [{"var": 2},
                                             {"op": "neg", "args": [{"const": 3.0}]}]},
                ]},
                {"const": -1.5},
            ]},
        ]},
        "then": {"leaf": 0, "output": {"slot": 2}},
        "else": {"leaf": 1, "output": {"value": -0.25}},
    }


def plain(obj: object) -> bool:
    if isinstance(obj, dict):
        return all(isinstance(k, str) and plain(v) for k, v in obj.items())
    if isinstance(obj, list):
        return all(plain(v) for v in obj)
    return obj is None or isinstance(obj, str | int | float)


@settings(max_examples=300, deadline=None)
@given(st.one_of([trees(n_inputs=4, kind=kind, n_outputs=3)
                  for kind in ("discrete", "continuous", "regression")]))
def test_round_trip_through_json_text(tree: Tree) -> None:
    data = to_json(tree)
    assert plain(data)
    assert from_json(data) == tree
    assert from_json(json.loads(json.dumps(data, allow_nan=False))) == tree


@settings(max_examples=200, deadline=None)
@given(exprs(n_inputs=3))
def test_expression_round_trip(expr: Expr) -> None:
    assert expr_from_json(json.loads(json.dumps(expr_to_json(expr)))) == expr


@pytest.mark.parametrize("value", [0.1 + 0.2, -0.0, 5e-324, 1.7976931348623157e308, -1 / 3])
def test_floats_survive_exactly(value: float) -> None:
    back = expr_from_json(json.loads(json.dumps(expr_to_json(Const(value)))))
    assert isinstance(back, Const)
    assert back.value == value and math.copysign(1.0, back.value) == math.copysign(1.0, value)


def test_ints_are_accepted_as_floats() -> None:
    assert expr_from_json({"op": "+", "args": [{"const": 1}, {"var": 0}]}) == BinOp(
        "+", Const(1.0), Var(0))


def broken(path: list[Any], value: Any) -> dict[str, Any]:
    """EXAMPLE_JSON with the node at ``path`` replaced by ``value``."""
    data: dict[str, Any] = json.loads(json.dumps(EXAMPLE_JSON))
    node: Any = data
    for step in path[:-1]:
        node = node[step]
    node[path[-1]] = value
    return data


BAD = [
    (["if", "args", 1], {"cnst": 0.5},
     "tree.if.args[1]: unknown key 'cnst' (expected one of const, var, op, call)"),
    (["if", "args", 1], {"const": "0.5"}, "tree.if.args[1].const: expected a number, got a string"),
    (["if", "args", 1], {"const": True}, "tree.if.args[1].const: expected a number, got a boolean"),
    (["if", "args", 1], {"const": math.inf},
     "tree.if.args[1].const: expected a finite number, got inf"),
    (["if", "args", 1], {"const": 1.0, "var": 0}, "tree.if.args[1]: unknown key 'var'"),
    (["if", "args", 0], {"var": -1}, "tree.if.args[0].var: expected an integer >= 0, got -1"),
    (["if", "args", 0], {"var": 1.0}, "tree.if.args[0].var: expected an integer >= 0, got 1.0"),
    (["if", "args", 0], {"op": "**", "args": [{"var": 0}, {"var": 1}]},
     "tree.if.args[0].op: unknown operator '**'"),
    (["if", "args", 0], {"op": "+", "args": [{"var": 0}]},
     "tree.if.args[0].args: expected 2 argument(s), got 1"),
    (["if", "args", 0], {"op": "neg", "args": {"var": 0}},
     "tree.if.args[0].args: expected a list, got an object"),
    (["if", "args", 0], {"call": "exp", "args": [{"var": 0}]},
     "tree.if.args[0].call: unknown function 'exp'"),
    (["if", "args", 0], {"call": "__import__", "args": ["os"]},
     "tree.if.args[0].call: unknown function '__import__'"),
    (["if", "args", 0], {}, "tree.if.args[0]: empty object (expected one of const, var, op, call)"),
    (["if", "args", 0], [0], "tree.if.args[0]: expected an object, got a list"),
    (["if", "op"], "<>", "tree.if.op: unknown comparison '<>'"),
    (["if", "args"], [{"var": 0}], "tree.if.args: expected 2 argument(s), got 1"),
    (["then", "output"], {"action": "1"}, "tree.then.output.action: expected an integer >= 0, "
                                          "got '1'"),
    (["then", "output"], {"learned": True}, "tree.then.output.learned: expected null, got True"),
    (["then", "output"], {"vote": 1},
     "tree.then.output: unknown key 'vote' (expected one of learned, action, slot, value)"),
    (["then", "leaf"], None, "tree.then.leaf: expected an integer >= 0, got None"),
    (["then", "colour"], "red", "tree.then: unknown key 'colour'"),
    (["else"], {"if": EXAMPLE_JSON["if"], "then": EXAMPLE_JSON["then"]},
     "tree.else: missing key 'else'"),
    (["else"], "leaf", "tree.else: expected an object, got a string"),
]


@pytest.mark.parametrize(("path", "value", "message"), BAD)
def test_malformed_json_is_located(path: list[Any], value: Any, message: str) -> None:
    with pytest.raises(IRError) as err:
        from_json(broken(path, value))
    assert str(err.value) == message


def test_root_path_prefix_is_configurable() -> None:
    with pytest.raises(IRError) as err:
        from_json({"leaf": 0}, path="doc.tree")
    assert str(err.value) == "doc.tree: missing key 'output'"


def test_absurdly_nested_expression_is_an_error_not_a_crash() -> None:
    data: dict[str, Any] = {"var": 0}
    for _ in range(5000):
        data = {"op": "neg", "args": [data]}
    with pytest.raises(IRError, match="nested too deeply"):
        expr_from_json(data)
    assert expr_from_json({"op": "neg", "args": [{"var": 0}]}) == Neg(Var(0))
