"""Compile an IR tree once into a plain Python function ``obs tuple -> leaf id``.

Fitness evaluation calls the tree at every environment step, so walking the IR per step
(``dtcc.ir.interpret``) would dominate the cost. Instead the typed IR is printed as Python
source with the shared printers of ``dtcc.ir.printers`` and compiled once. Only code that
dtcc generates from a constructed IR is compiled and executed here — never phenotype text,
which reaches the IR through the parser alone.

Semantics match the interpreter exactly: Python floats are IEEE doubles and comparisons with
NaN are false (``!=`` true), so NaN takes the ``else`` branch. Python's ``/`` raises on zero
divisors, so every division is lifted into a local computed by ``dtcc.ir.semantics.div``
just before the test that needs it (expressions are pure, so only the place changes, never
the value); ``min``/``max`` become ``fmin``/``fmax``. Trees nested deeper than Python's
parser allows (about 100 indentation levels) get a table-driven evaluator whose tests are
still compiled, one small function each, so no tree is too deep.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Final

from dtcc.errors import IRError
from dtcc.ir.nodes import BinOp, Call, Compare, Const, Expr, Leaf, Neg, Split, Tree, Var
from dtcc.ir.printers import print_compare, print_expr
from dtcc.ir.semantics import div, fmax, fmin
from dtcc.ir.walk import depth, expr_vars, splits

__all__ = ["TreeFunction", "clear_cache", "closure_source", "compile_tree"]

TreeFunction = Callable[[tuple[float, ...]], int]
"""A compiled tree: observation tuple (after the feature stage) -> id of the leaf that fires."""

MAX_NESTED_DEPTH: Final = 80
"""Deepest tree compiled as nested if/else (CPython refuses more than 100 indent levels)."""

_TEMP_BASE: Final = 1 << 40  # Var indices at or above this name lifted division temporaries
_CACHE_SIZE: Final = 4096
_cache: OrderedDict[tuple[Tree, int | None, tuple[int, ...]], TreeFunction] = OrderedDict()


def _var(index: int) -> str:
    return f"_d{index - _TEMP_BASE}" if index >= _TEMP_BASE else f"x{index}"


def _call(fn: str, args: list[str]) -> str:
    name = {"min": "fmin", "max": "fmax"}.get(fn, fn)
    return f"{name}({', '.join(args)})"


@dataclass
class _Lifter:
    """Replaces each division by a temporary and records ``temp = div(left, right)`` lines."""

    lines: list[str] = field(default_factory=list)
    count: int = 0

    def expr(self, node: Expr) -> Expr:
        match node:
            case Const() | Var():
                return node
            case Neg(operand=operand):
                return Neg(self.expr(operand))
            case Call(fn=fn, args=args):
                return Call(fn, tuple(self.expr(a) for a in args))
            case BinOp(op="/", left=left, right=right):
                a, b = self.expr(left), self.expr(right)
                temp = Var(_TEMP_BASE + self.count)
                self.count += 1
                self.lines.append(f"{_var(temp.index)} = div({_text(a)}, {_text(b)})")
                return temp
            case BinOp(op=op, left=left, right=right):
                return BinOp(op, self.expr(left), self.expr(right))
            case _:
                raise TypeError(f"not an expression node: {type(node).__name__}")

    def test(self, test: Compare) -> tuple[list[str], str]:
        """The temp lines this test needs, and the test's text over the temps."""
        if not (_divides(test.left) or _divides(test.right)):
            return [], print_compare(test, _var, _call)  # nothing to lift: print as it is
        start = len(self.lines)
        lifted = Compare(test.op, self.expr(test.left), self.expr(test.right))
        return self.lines[start:], print_compare(lifted, _var, _call)


def _divides(expr: Expr) -> bool:
    stack = [expr]
    while stack:
        match stack.pop():
            case BinOp(op=op, left=left, right=right):
                if op == "/":
                    return True
                stack += (left, right)
            case Neg(operand=operand):
                stack.append(operand)
            case Call(args=args):
                stack.extend(args)
    return False


def _text(expr: Expr) -> str:
    return print_expr(expr, _var, _call)


def _prologue(tests: list[Compare], n_inputs: int | None) -> list[str]:
    """Load exactly the inputs the tests read into locals ``x<i>``."""
    used: set[int] = set()
    for test in tests:
        used.update(expr_vars(test.left))
        used.update(expr_vars(test.right))
    if n_inputs is not None and used and max(used) >= n_inputs:
        raise IRError(f"tree reads x[{max(used)}] but the task has {n_inputs} inputs")
    return [f"    x{i} = obs[{i}]" for i in sorted(used)]


def _nested_source(tree: Tree, n_inputs: int | None) -> str:
    lines = ["def policy(obs):", *_prologue([s.test for s in splits(tree)], n_inputs)]
    lifter = _Lifter()

    def emit(node: Tree, pad: str) -> None:
        match node:
            case Leaf(id=leaf_id):
                lines.append(f"{pad}return {leaf_id}")
            case Split(test=test, then=then, other=other):
                temps, text = lifter.test(test)
                lines.extend(pad + t for t in temps)
                lines.append(f"{pad}if {text}:")
                emit(then, pad + "    ")
                lines.append(f"{pad}else:")
                emit(other, pad + "    ")
            case _:
                raise TypeError(f"not a tree node: {type(node).__name__}")

    emit(tree, "    ")
    return "\n".join(lines) + "\n"


def _table_source(nodes: list[Split], n_inputs: int | None) -> str:
    """One small compiled function ``_t<i>(obs) -> bool`` per split, none nested."""
    lines: list[str] = []
    for i, node in enumerate(nodes):
        temps, text = _Lifter().test(node.test)
        lines.append(f"def _t{i}(obs):")
        lines.extend(_prologue([node.test], n_inputs))
        lines.extend("    " + t for t in temps)
        lines.append(f"    return {text}")
    return "\n".join(lines) + "\n"


def _namespace() -> dict[str, object]:
    """Globals of generated code: the IEEE helpers and ``abs``, no other builtins."""
    return {"__builtins__": {}, "abs": abs, "div": div, "fmin": fmin, "fmax": fmax}


def _table_policy(tree: Split, n_inputs: int | None) -> TreeFunction:
    """An iterative evaluator over a branch table; ``~id`` (negative) marks a leaf."""
    nodes = splits(tree)
    position = {id(node): i for i, node in enumerate(nodes)}

    def ref(child: Tree) -> int:
        return ~child.id if isinstance(child, Leaf) else position[id(child)]

    namespace = _namespace()
    exec(compile(_table_source(nodes, n_inputs), "<dtcc-tests>", "exec"), namespace)
    tests: list[Callable[[tuple[float, ...]], bool]] = [
        namespace[f"_t{i}"] for i in range(len(nodes))  # type: ignore[misc]
    ]
    then = [ref(node.then) for node in nodes]
    other = [ref(node.other) for node in nodes]

    def policy(obs: tuple[float, ...]) -> int:
        node = 0
        while node >= 0:
            node = then[node] if tests[node](obs) else other[node]
        return ~node

    return policy


def closure_source(tree: Tree, n_inputs: int | None = None) -> str:
    """The Python source ``compile_tree`` compiles for a tree (nested form), for reading."""
    return _nested_source(tree, n_inputs)


def compile_tree(tree: Tree, n_inputs: int | None = None) -> TreeFunction:
    """Compile a tree into ``policy(obs) -> leaf id``, cached by tree (trees are hashable).

    Args:
        tree: The IR tree; leaf ids are returned as they are (they key the Q-tables).
        n_inputs: If given, a tree reading an input beyond it is refused up front.

    Raises:
        IRError: The tree reads an input the task does not have.
    """
    try:
        key = (tree, n_inputs, _negative_zeros(tree))
        cached = _cache.get(key)
    except RecursionError:  # hashing recurses; a tree thousands deep is simply not cached
        return _build(tree, n_inputs)
    if cached is not None:
        _cache.move_to_end(key)
        return cached
    policy = _build(tree, n_inputs)
    _cache[key] = policy
    if len(_cache) > _CACHE_SIZE:
        _cache.popitem(last=False)
    return policy


def _build(tree: Tree, n_inputs: int | None) -> TreeFunction:
    if isinstance(tree, Leaf):
        leaf_id = tree.id
        return lambda obs: leaf_id
    if depth(tree) <= MAX_NESTED_DEPTH:
        namespace = _namespace()
        try:
            code = compile(_nested_source(tree, n_inputs), "<dtcc-policy>", "exec")
        except (SyntaxError, RecursionError, MemoryError):
            return _table_policy(tree, n_inputs)
        exec(code, namespace)
        return namespace["policy"]  # type: ignore[return-value]
    return _table_policy(tree, n_inputs)


def _negative_zeros(tree: Tree) -> tuple[int, ...]:
    """Where ``-0.0`` constants sit, in a fixed walk over the tests' constants.

    Trees compare by value and ``Const(-0.0) == Const(0.0)``, but ``x / -0.0`` is ``-inf``
    where ``x / 0.0`` is ``inf``: without this the cache would hand one tree the other's
    function (hypothesis found it).
    """
    found, at = [], 0
    for split in splits(tree):
        stack: list[Expr] = [split.test.left, split.test.right]
        while stack:
            match stack.pop():
                case Const(value=value):
                    if value == 0.0 and math.copysign(1.0, value) < 0:
                        found.append(at)
                    at += 1
                case Neg(operand=operand):
                    stack.append(operand)
                case BinOp(left=left, right=right):
                    stack += (left, right)
                case Call(args=args):
                    stack.extend(args)
    return tuple(found)


def clear_cache() -> None:
    """Forget every compiled tree (tests use it to measure compilation)."""
    _cache.clear()
