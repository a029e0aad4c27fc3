"""The depth limits every tree and expression dtcc loads must respect, checked in one place.

Most of dtcc walks trees with explicit stacks, but not everything can: the frozen nodes'
generated ``==`` and ``hash`` recurse (about 2.5 Python frames per level), so do sympy, the
expression printers and CPython's own parser when it reads emitted code (it refuses more
than 200 nested parentheses and 100 indentation levels). Rather than a ``RecursionError``
somewhere downstream, a tree deeper than these limits is refused where it enters dtcc —
``dtcc.ir.parse`` of DSL text and ``dtcc.ir.from_json`` of policy JSON — with one line, and
the emitters check again for trees built in memory.

Every thesis tree is far inside them (its deepest tree has under ten splits; ``dot`` over
eight inputs is nine levels): ``MAX_SPLIT_DEPTH + MAX_EXPR_DEPTH`` nested nodes compare and
hash well inside CPython's default recursion limit of 1000, and an expression of
``MAX_EXPR_DEPTH`` levels prints with fewer nested parentheses than CPython accepts.
"""

from __future__ import annotations

from typing import Final

from dtcc.errors import IRError
from dtcc.ir.nodes import BinOp, Call, Expr, Neg, Split, Tree

__all__ = ["MAX_EXPR_DEPTH", "MAX_SPLIT_DEPTH", "DepthError", "check_depth", "check_expr_depth",
           "expr_depth"]

MAX_SPLIT_DEPTH: Final = 200
"""Most splits on one root-to-leaf path (a lone leaf has depth 0)."""

MAX_EXPR_DEPTH: Final = 64
"""Most nested nodes in one side of a comparison (a constant or variable has depth 1)."""


class DepthError(IRError):
    """A tree or expression deeper than the documented limits; a search scores it invalid."""


def expr_depth(expr: Expr) -> int:
    """Nodes on the longest path from ``expr`` to a constant or variable, iteratively."""
    best = 0
    stack: list[tuple[Expr, int]] = [(expr, 1)]
    while stack:
        node, level = stack.pop()
        best = max(best, level)
        match node:
            case BinOp(left=left, right=right):
                stack += ((left, level + 1), (right, level + 1))
            case Neg(operand=operand):
                stack.append((operand, level + 1))
            case Call(args=args):
                stack.extend((a, level + 1) for a in args)
    return best


def check_expr_depth(expr: Expr, where: str = "ir") -> Expr:
    """``expr`` itself, or ``DepthError`` when it nests deeper than ``MAX_EXPR_DEPTH``."""
    found = expr_depth(expr)
    if found > MAX_EXPR_DEPTH:
        raise DepthError(f"expression nests {found} levels deep; dtcc's limit is "
                         f"{MAX_EXPR_DEPTH} (dtcc.ir.limits.MAX_EXPR_DEPTH)", where=where)
    return expr


def check_depth(tree: Tree, where: str = "ir") -> Tree:
    """``tree`` itself, or ``DepthError`` when it or one of its tests is too deep.

    Raises:
        DepthError: More than ``MAX_SPLIT_DEPTH`` splits on a path, or a test's side deeper
            than ``MAX_EXPR_DEPTH``.
    """
    stack: list[tuple[Tree, int]] = [(tree, 0)]
    while stack:
        node, level = stack.pop()
        if not isinstance(node, Split):
            continue
        if level + 1 > MAX_SPLIT_DEPTH:
            raise DepthError(f"tree nests more than {MAX_SPLIT_DEPTH} splits deep, dtcc's "
                             "limit (dtcc.ir.limits.MAX_SPLIT_DEPTH)", where=where)
        check_expr_depth(node.test.left, where)
        check_expr_depth(node.test.right, where)
        stack += ((node.then, level + 1), (node.other, level + 1))
    return tree
