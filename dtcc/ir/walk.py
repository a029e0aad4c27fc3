"""Small structural helpers over IR trees that every later stage needs.

They are iterative where trees can be deep (an evolved tree with a 1024-codon genotype can
nest hundreds of splits), so no stage hits Python's recursion limit.
"""

from __future__ import annotations

from collections.abc import Iterator

from dtcc.ir.nodes import BinOp, Call, Compare, Const, Expr, Leaf, Neg, Split, Tree, Var

__all__ = ["depth", "expr_vars", "leaves", "number_leaves", "splits", "tree_vars"]


def leaves(tree: Tree) -> list[Leaf]:
    """The leaves in pre-order (then before else), the order their ids follow."""
    found: list[Leaf] = []
    stack: list[Tree] = [tree]
    while stack:  # class checks, not ``match``: this runs for every individual
        node = stack.pop()
        if node.__class__ is Leaf:
            found.append(node)  # type: ignore[arg-type]
        elif node.__class__ is Split:
            stack.append(node.other)  # type: ignore[union-attr]
            stack.append(node.then)  # type: ignore[union-attr]
        else:
            raise TypeError(f"not a tree node: {type(node).__name__}")
    return found


def splits(tree: Tree) -> list[Split]:
    """The split nodes in pre-order."""
    found: list[Split] = []
    stack: list[Tree] = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, Split):
            found.append(node)
            stack.append(node.other)
            stack.append(node.then)
    return found


def depth(tree: Tree) -> int:
    """Number of splits on the longest root-to-leaf path (a lone leaf has depth 0)."""
    best = 0
    stack: list[tuple[Tree, int]] = [(tree, 0)]
    while stack:
        node, level = stack.pop()
        if isinstance(node, Split):
            stack.append((node.then, level + 1))
            stack.append((node.other, level + 1))
        else:
            best = max(best, level)
    return best


def number_leaves(tree: Tree) -> Tree:
    """The same tree with leaf ids renumbered 0, 1, … in pre-order (after a pass removed some)."""
    counter = iter(range(1 << 62))

    def rebuild(node: Tree) -> Tree:
        match node:
            case Leaf(output=output):
                return Leaf(next(counter), output)
            case Split(test=test, then=then, other=other):
                new_then = rebuild(then)
                return Split(test, new_then, rebuild(other))
            case _:
                raise TypeError(f"not a tree node: {type(node).__name__}")

    return rebuild(tree)


def expr_vars(expr: Expr) -> Iterator[int]:
    """Indices of the variables an expression reads, in reading order, with repeats."""
    stack: list[Expr] = [expr]
    while stack:
        node = stack.pop()
        match node:
            case Var(index=index):
                yield index
            case Const():
                pass
            case BinOp(left=left, right=right):
                stack.append(right)
                stack.append(left)
            case Neg(operand=operand):
                stack.append(operand)
            case Call(args=args):
                stack.extend(reversed(args))
            case _:
                raise TypeError(f"not an expression node: {type(node).__name__}")


def tree_vars(tree: Tree) -> set[int]:
    """Indices of all inputs any split of the tree reads."""
    used: set[int] = set()
    for split in splits(tree):
        test: Compare = split.test
        used.update(expr_vars(test.left))
        used.update(expr_vars(test.right))
    return used
