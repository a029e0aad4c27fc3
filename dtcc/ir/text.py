"""IR back to the policy DSL, in one canonical spelling that parses back to the same tree.

``parse(to_text(t)) == t`` for every tree (pycparser's parse → generate → parse round trip is
the model). Two spellings need care because the parser reads a sign glued to a number as
part of the literal: a negative constant prints as ``-0.5`` (one ``Const``), and a negation
of a constant prints as ``-(0.5)`` so it reads back as ``Neg``. Floats print with
``format_float`` (the shortest repr), so every double, ``-0.0`` included, survives.

Trees are printed with an explicit stack: evolved trees nest hundreds of splits deep.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Final

from dtcc.errors import IRError
from dtcc.ir.nodes import (
    Action,
    Compare,
    Expr,
    Leaf,
    Learned,
    Output,
    Slot,
    Split,
    Tree,
    Value,
)
from dtcc.ir.printers import format_float, print_expr

__all__ = ["KEYWORDS", "compare_to_text", "expr_to_text", "output_text", "to_text"]

KEYWORDS: Final = frozenset(
    "if then else leaf action slot value lt gt le ge eq ne abs min max dot".split()
)
"""Words the DSL reserves; an input with one of these names can only be written ``x[i]``."""

VarNamer = Callable[[int], str]


def _index_namer(index: int) -> str:
    return f"x[{index}]"


def _namer(names: Sequence[str] | None) -> VarNamer:
    if names is None:
        return _index_namer
    usable = [n.isidentifier() and n not in KEYWORDS and n.isascii() for n in names]

    def name(index: int) -> str:
        if index < len(names) and usable[index]:
            return names[index]
        return f"x[{index}]"

    return name


def output_text(output: Output) -> str:
    """The DSL spelling of a leaf output (also used in type-check messages)."""
    match output:
        case Learned():
            return "leaf"
        case Action(k=k):
            return f"action({k})"
        case Slot(k=k):
            return f"slot({k})"
        case Value(v=v):
            return f"value({format_float(v)})"
        case _:
            raise IRError(f"not a leaf output: {type(output).__name__}")


def _expr(node: Expr, var: VarNamer) -> str:
    # A negated constant stays detached from its sign ("-(0.5)"): "-0.5" is one literal.
    return print_expr(node, var, detach_constants=True)


def expr_to_text(expr: Expr, names: Sequence[str] | None = None) -> str:
    """An expression in DSL syntax; inputs as ``x[i]``, or by name when ``names`` is given."""
    return _expr(expr, _namer(names))


def compare_to_text(test: Compare, names: Sequence[str] | None = None) -> str:
    """A comparison in infix DSL syntax (``left op right``)."""
    var = _namer(names)
    return f"{_expr(test.left, var)} {test.op} {_expr(test.right, var)}"


def to_text(tree: Tree, indent: bool = False, names: Sequence[str] | None = None) -> str:
    """The canonical DSL text of ``tree``.

    Args:
        tree: The tree to print.
        indent: Print one split or leaf per line, branches indented by four spaces and
            ``else if`` chains kept flat, for people; the default is one line, for tools.
        names: Input names to print instead of ``x[i]`` (a task's ``input_names``); names
            that are DSL keywords or not identifiers still print as ``x[i]``.

    Returns:
        Text that ``parse`` (given a task with the same names, if ``names`` was used) turns
        back into an equal tree.
    """
    var = _namer(names)
    return _indented(tree, var) if indent else _flat(tree, var)


def _flat(tree: Tree, var: VarNamer) -> str:
    parts: list[str] = []
    stack: list[Tree | str] = [tree]
    while stack:
        item = stack.pop()
        match item:
            case str():
                parts.append(item)
            case Leaf(output=output):
                parts.append(output_text(output))
            case Split(test=test, then=then, other=other):
                parts.append(f"if {_expr(test.left, var)} {test.op} {_expr(test.right, var)} then ")
                stack.extend((other, " else ", then))
            case _:
                raise IRError(f"not a tree node: {type(item).__name__}")
    return "".join(parts)


def _indented(tree: Tree, var: VarNamer) -> str:
    lines: list[str] = []
    # (node or finished line, indentation level, text to put before the node)
    stack: list[tuple[Tree | str, int, str]] = [(tree, 0, "")]
    while stack:
        item, level, lead = stack.pop()
        pad = "    " * level
        match item:
            case str():
                lines.append(pad + item)
            case Leaf(output=output):
                lines.append(pad + lead + output_text(output))
            case Split(test=test, then=then, other=other):
                cond = f"{_expr(test.left, var)} {test.op} {_expr(test.right, var)}"
                lines.append(f"{pad}{lead}if {cond} then")
                if isinstance(other, Split):
                    stack.append((other, level, "else "))
                else:
                    stack.append((other, level + 1, ""))
                    stack.append(("else", level, ""))
                stack.append((then, level + 1, ""))
            case _:
                raise IRError(f"not a tree node: {type(item).__name__}")
    return "\n".join(lines)
