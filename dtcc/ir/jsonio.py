"""IR to and from plain JSON data: the ``"tree"`` of a ``dtcc.policy/1`` file.

The shape is tagged and readable, one JSON object per node, using only dicts, lists, strings,
ints, floats and null::

    tree        {"if": <compare>, "then": <tree>, "else": <tree>}
              | {"leaf": <id: int >= 0>, "output": <output>}
    output      {"learned": null} | {"action": <k>} | {"slot": <k>} | {"value": <float>}
    compare     {"op": "<" | "<=" | ">" | ">=" | "==" | "!=", "args": [<expr>, <expr>]}
    expr        {"const": <float>}                 a finite number
              | {"var": <index: int >= 0>}         the input x[index]
              | {"op": "+" | "-" | "*" | "/", "args": [<expr>, <expr>]}
              | {"op": "neg", "args": [<expr>]}    unary minus
              | {"call": "abs" | "min" | "max", "args": [<expr>, ...]}

For example ``if x[0] < 0.5 then leaf else action(1)`` is::

    {"if": {"op": "<", "args": [{"var": 0}, {"const": 0.5}]},
     "then": {"leaf": 0, "output": {"learned": null}},
     "else": {"leaf": 1, "output": {"action": 1}}}

Floats are written as Python floats, which ``json`` prints with ``repr``, so every double
reads back exactly; ints are accepted where a float is expected, booleans never are.
``from_json`` validates every key and value and reports the first problem at a JSON path
(``tree.then.else.if.args[0]: unknown key 'cnst'``); it never evaluates anything. Trees are
walked with explicit stacks, because evolved trees nest hundreds of splits deep.
"""

from __future__ import annotations

from typing import Any, Final, TypeAlias, cast

from dtcc.errors import IRError
from dtcc.ir.limits import MAX_EXPR_DEPTH, DepthError, check_depth, check_expr_depth
from dtcc.ir.nodes import (
    ARITH_OPS,
    COMPARE_OPS,
    FUNCTIONS,
    Action,
    ArithOp,
    BinOp,
    Call,
    Compare,
    CompareOp,
    Const,
    Expr,
    FunctionName,
    Leaf,
    Learned,
    Neg,
    Output,
    Slot,
    Split,
    Tree,
    Value,
    Var,
)

__all__ = ["compare_from_json", "compare_to_json", "expr_from_json", "expr_to_json",
           "from_json", "to_json"]

Json: TypeAlias = dict[str, Any]

_OUTPUT_KEYS: Final = ("learned", "action", "slot", "value")


# --- writing ---------------------------------------------------------------------------------


def expr_to_json(expr: Expr) -> Json:
    """One expression as tagged JSON data (shape in the module docstring)."""
    match expr:
        case Const(value=value):
            return {"const": value}
        case Var(index=index):
            return {"var": index}
        case Neg(operand=operand):
            return {"op": "neg", "args": [expr_to_json(operand)]}
        case BinOp(op=op, left=left, right=right):
            return {"op": op, "args": [expr_to_json(left), expr_to_json(right)]}
        case Call(fn=fn, args=args):
            return {"call": fn, "args": [expr_to_json(a) for a in args]}
        case _:
            raise IRError(f"not an expression node: {type(expr).__name__}")


def compare_to_json(test: Compare) -> Json:
    """A comparison as ``{"op": …, "args": [left, right]}``."""
    return {"op": test.op, "args": [expr_to_json(test.left), expr_to_json(test.right)]}


def _output_to_json(output: Output) -> Json:
    match output:
        case Learned():
            return {"learned": None}
        case Action(k=k):
            return {"action": k}
        case Slot(k=k):
            return {"slot": k}
        case Value(v=v):
            return {"value": v}
        case _:
            raise IRError(f"not a leaf output: {type(output).__name__}")


def to_json(tree: Tree) -> Json:
    """A tree as tagged JSON data; ``json.dumps`` of the result needs no custom encoder."""
    result: Json = {}
    # (node, the dict that receives it); a split's dict is filled before its children.
    stack: list[tuple[Tree, Json]] = [(tree, result)]
    while stack:
        node, slot = stack.pop()
        match node:
            case Leaf(id=leaf_id, output=output):
                slot.update({"leaf": leaf_id, "output": _output_to_json(output)})
            case Split(test=test, then=then, other=other):
                then_json: Json = {}
                else_json: Json = {}
                slot.update({"if": compare_to_json(test), "then": then_json, "else": else_json})
                stack.append((other, else_json))
                stack.append((then, then_json))
            case _:
                raise IRError(f"not a tree node: {type(node).__name__}")
    return result


# --- reading ---------------------------------------------------------------------------------


def _object(obj: object, path: str, keys: tuple[str, ...]) -> Json:
    """``obj`` as a dict with exactly ``keys``."""
    if not isinstance(obj, dict):
        raise IRError(f"expected an object, got {_kind(obj)}", where=path)
    for key in obj:
        if key not in keys:
            raise IRError(f"unknown key {key!r}", where=path)
    for key in keys:
        if key not in obj:
            raise IRError(f"missing key {key!r}", where=path)
    return obj


def _kind(obj: object) -> str:
    names = {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
             int: "an integer", float: "a number", type(None): "null"}
    return names.get(type(obj), type(obj).__name__)


def _index(obj: object, path: str) -> int:
    if isinstance(obj, bool) or not isinstance(obj, int) or obj < 0:
        raise IRError(f"expected an integer >= 0, got {obj!r}", where=path)
    return obj


def _number(obj: object, path: str) -> float:
    if isinstance(obj, bool) or not isinstance(obj, int | float):
        raise IRError(f"expected a number, got {_kind(obj)}", where=path)
    value = float(obj)
    if value - value != 0.0:  # inf or NaN: json.loads accepts them, the IR does not
        raise IRError(f"expected a finite number, got {obj!r}", where=path)
    return value


def _args(obj: Json, path: str, count: int) -> list[Any]:
    args = obj["args"]
    if not isinstance(args, list):
        raise IRError(f"expected a list, got {_kind(args)}", where=f"{path}.args")
    if len(args) != count:
        raise IRError(f"expected {count} argument(s), got {len(args)}", where=f"{path}.args")
    return args


def _tag(obj: object, path: str, tags: tuple[str, ...]) -> str:
    """Which of ``tags`` keys ``obj``; the node kinds are told apart by their first key."""
    if not isinstance(obj, dict):
        raise IRError(f"expected an object, got {_kind(obj)}", where=path)
    found = [key for key in tags if key in obj]
    if not found:
        unknown = next(iter(obj), None)
        what = f"unknown key {unknown!r}" if unknown is not None else "empty object"
        raise IRError(f"{what} (expected one of {', '.join(tags)})", where=path)
    return found[0]


def expr_from_json(obj: object, path: str = "expr") -> Expr:
    """Read one expression; raises ``IRError`` at ``path`` (a JSON path) when malformed."""
    try:
        expr = _expr(obj, path)
    except RecursionError:
        raise DepthError(f"expression nested too deeply; dtcc's limit is {MAX_EXPR_DEPTH} "
                         "levels (dtcc.ir.limits.MAX_EXPR_DEPTH)", where=path) from None
    return check_expr_depth(expr, path)


def _expr(obj: object, path: str) -> Expr:
    tag = _tag(obj, path, ("const", "var", "op", "call"))
    if tag == "const":
        return Const(_number(_object(obj, path, ("const",))["const"], f"{path}.const"))
    if tag == "var":
        return Var(_index(_object(obj, path, ("var",))["var"], f"{path}.var"))
    node = _object(obj, path, (tag, "args"))
    name = node[tag]
    if tag == "call":
        if not isinstance(name, str) or name not in FUNCTIONS:
            raise IRError(f"unknown function {name!r}", where=f"{path}.call")
        args = _args(node, path, FUNCTIONS[name])
        parsed = tuple(_expr(a, f"{path}.args[{i}]") for i, a in enumerate(args))
        return Call(cast(FunctionName, name), parsed)
    if name == "neg":
        return Neg(_expr(_args(node, path, 1)[0], f"{path}.args[0]"))
    if not isinstance(name, str) or name not in ARITH_OPS:
        raise IRError(f"unknown operator {name!r}", where=f"{path}.op")
    left, right = _args(node, path, 2)
    return BinOp(cast(ArithOp, name), _expr(left, f"{path}.args[0]"),
                 _expr(right, f"{path}.args[1]"))


def compare_from_json(obj: object, path: str = "compare") -> Compare:
    """Read one comparison ``{"op": …, "args": [left, right]}``."""
    node = _object(obj, path, ("op", "args"))
    op = node["op"]
    if not isinstance(op, str) or op not in COMPARE_OPS:
        raise IRError(f"unknown comparison {op!r}", where=f"{path}.op")
    left, right = _args(node, path, 2)
    return Compare(cast(CompareOp, op), expr_from_json(left, f"{path}.args[0]"),
                   expr_from_json(right, f"{path}.args[1]"))


def _output_from_json(obj: object, path: str) -> Output:
    tag = _tag(obj, path, _OUTPUT_KEYS)
    value = _object(obj, path, (tag,))[tag]
    where = f"{path}.{tag}"
    if tag == "learned":
        if value is not None:
            raise IRError(f"expected null, got {value!r}", where=where)
        return Learned()
    if tag == "action":
        return Action(_index(value, where))
    if tag == "slot":
        return Slot(_index(value, where))
    return Value(_number(value, where))


def from_json(obj: object, path: str = "tree") -> Tree:
    """Read a tree written by ``to_json`` (or by hand), validating every node.

    Args:
        obj: Plain JSON data, as ``json.load`` returns it.
        path: The JSON path of ``obj`` in its document, the prefix of every error location.

    Raises:
        IRError: At the JSON path of the first malformed node, e.g.
            ``tree.then.if.args[0]: unknown key 'cnst' (expected one of const, var, op, call)``.
    """
    built: list[Tree] = []
    # Post-order with an explicit stack: a split's test is read on the way down, the node
    # itself is built on the way up once both branches are on ``built``.
    stack: list[tuple[object, str, Compare | None]] = [(obj, path, None)]
    while stack:
        item, where, test = stack.pop()
        if test is not None:
            other = built.pop()
            built.append(Split(test, built.pop(), other))
            continue
        if _tag(item, where, ("if", "leaf")) == "leaf":
            node = _object(item, where, ("leaf", "output"))
            output = _output_from_json(node["output"], f"{where}.output")
            built.append(Leaf(_index(node["leaf"], f"{where}.leaf"), output))
        else:
            node = _object(item, where, ("if", "then", "else"))
            stack.append((None, where, compare_from_json(node["if"], f"{where}.if")))
            stack.append((node["else"], f"{where}.else", None))
            stack.append((node["then"], f"{where}.then", None))
    return check_depth(built[0], path)
