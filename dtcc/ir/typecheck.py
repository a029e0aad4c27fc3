"""Check that a tree fits a task: the inputs it reads exist and its leaves fit the outputs.

The node constructors already guarantee that a tree is well formed on its own (a split tests
a comparison of two real expressions, a leaf holds an output). What they cannot know is the
task: how many inputs there are and what a leaf may answer. That is checked here, once, so
the fitness loop and every emitter may index observations and action tables without guards.

Locations use the path vocabulary of the JSON form (``tree.then.else.if.args[0]``), so a
message points at the same place whether the tree came from a phenotype or a policy file.
"""

from __future__ import annotations

from typing import Final, TypeAlias

from dtcc.errors import IRError
from dtcc.ir.nodes import (
    Action,
    BinOp,
    Call,
    Compare,
    Const,
    Expr,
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
from dtcc.ir.program import OUTPUT_KINDS, Signature
from dtcc.ir.text import output_text

__all__ = ["output_problem", "typecheck", "variable_problem"]

# What a leaf may answer per output kind. Learned leaves are resolved by Q-learning: over
# discrete actions or class labels, or over the evolved continuous action slots (chapter 4).
_ALLOWED: Final[dict[str, tuple[type, ...]]] = {
    "discrete": (Learned, Action),
    "classes": (Learned, Action),
    "continuous": (Learned, Slot),
    "regression": (Value,),
}
_SPELLING: Final = {
    "discrete": "leaf or action(k)",
    "classes": "leaf or action(k)",
    "continuous": "leaf or slot(k)",
    "regression": "value(v)",
}


def output_problem(output: Output, task: Signature) -> str | None:
    """Why ``output`` cannot be a leaf of ``task``'s trees, or None when it fits.

    Shared with the parser, which reports the same problem at the phenotype's line:column.
    """
    kind = task.output_kind
    if kind not in OUTPUT_KINDS:
        return f"unknown output kind {kind!r}"
    if not isinstance(output, _ALLOWED[kind]):
        return f"{output_text(output)} does not fit a {kind} task (expected {_SPELLING[kind]})"
    if isinstance(output, Action | Slot) and output.k >= task.n_outputs:
        what = "slots" if isinstance(output, Slot) else "outputs"
        return f"{output_text(output)} is out of range (the task has {task.n_outputs} {what})"
    return None


def variable_problem(index: int, task: Signature) -> str | None:
    """Why input ``index`` cannot be read in ``task``, or None when it exists."""
    if index >= task.n_inputs:
        return f"x[{index}] is out of range (the task has {task.n_inputs} inputs)"
    return None


# A path as a linked list of steps ("then", "else"), rendered only when something fails, so
# checking a deep tree stays linear.
_Trail: TypeAlias = "tuple[_Trail, str] | None"


def _render(trail: _Trail) -> str:
    steps: list[str] = []
    while trail is not None:
        trail, step = trail
        steps.append(step)
    return ".".join(["tree", *reversed(steps)])


def typecheck(tree: Tree, task: Signature) -> None:
    """Raise ``IRError`` at the first place where ``tree`` does not fit ``task``.

    Iterative over the tree (evolved trees nest hundreds of splits deep). The location is a
    JSON path such as ``tree.then.else.if.args[0]``.
    """
    stack: list[tuple[Tree, _Trail]] = [(tree, None)]
    while stack:
        node, trail = stack.pop()
        match node:
            case Leaf(output=output):
                problem = output_problem(output, task)
                if problem is not None:
                    raise IRError(f"leaf {node.id}: {problem}", where=f"{_render(trail)}.output")
            case Split(test=test, then=then, other=other):
                problem, step = _compare_problem(test, task)
                if problem is not None:
                    raise IRError(problem, where=f"{_render(trail)}.if{step}")
                stack.append((other, (trail, "else")))
                stack.append((then, (trail, "then")))
            case _:
                raise IRError(f"not a tree node: {type(node).__name__}", where=_render(trail))


def _compare_problem(test: Compare, task: Signature) -> tuple[str | None, str]:
    """What is wrong with a split's test, and where in it (``.args[0].args[1]``)."""
    if not isinstance(test, Compare):
        return f"a split must test a comparison, got {type(test).__name__}", ""
    for i, side in enumerate((test.left, test.right)):
        problem, step = _expr_problem(side, task)
        if problem is not None:
            return problem, f".args[{i}]{step}"
    return None, ""


def _expr_problem(expr: Expr, task: Signature) -> tuple[str | None, str]:
    match expr:
        case Const():
            return None, ""
        case Var(index=index):
            return variable_problem(index, task), ""
        case Neg(operand=operand):
            children: tuple[Expr, ...] = (operand,)
        case BinOp(left=left, right=right):
            children = (left, right)
        case Call(args=args):
            children = args
        case _:
            return f"expected a real expression, got {type(expr).__name__}", ""
    for i, child in enumerate(children):
        problem, step = _expr_problem(child, task)
        if problem is not None:
            return problem, f".args[{i}]{step}"
    return None, ""
