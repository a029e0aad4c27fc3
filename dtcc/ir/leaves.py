"""Fix every ``Learned()`` leaf of a trained tree to the action its Q-table settled on.

Training ends with a tree whose leaves still say "learned" and a table of each leaf's greedy
action; everything after training (the policy file, the emitters, greedy tests, coverage)
needs the fixed tree. One implementation serves them all, iterative because evolved trees
can nest thousands of splits deep.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from dtcc.errors import DtccError
from dtcc.ir.nodes import Action, Leaf, Learned, Output, Slot, Split, Tree

__all__ = ["replace_leaves", "resolve_leaves"]


def resolve_leaves(tree: Tree, leaf_actions: Mapping[int, int | None] | None = None, *,
                   slots: bool = False) -> Tree:
    """The tree with every ``Learned`` leaf fixed to ``leaf_actions[id]``.

    Args:
        tree: The trained tree.
        leaf_actions: The greedy action (or slot) per learned leaf id.
        slots: Fix learned leaves to ``Slot(k)`` (continuous tasks) instead of ``Action(k)``.

    Raises:
        DtccError: A learned leaf has no action in ``leaf_actions``.
    """
    fixed: Callable[[int], Output] = Slot if slots else Action
    actions = leaf_actions or {}

    def output(leaf: Leaf) -> Output:
        if not isinstance(leaf.output, Learned):
            return leaf.output
        action = actions.get(leaf.id)
        if action is None:
            raise DtccError(f"leaves.{leaf.id}", f"leaf {leaf.id} is learned but has no "
                                                 "recorded action (unresolved)")
        return fixed(int(action))

    return replace_leaves(tree, output)


def replace_leaves(tree: Tree, output: Callable[[Leaf], Output]) -> Tree:
    """The same tree with each leaf's output replaced by ``output(leaf)`` (ids kept).

    A post-order rebuild with an explicit stack of (node, children done?) items.
    """
    done: list[Tree] = []
    stack: list[tuple[Tree, bool]] = [(tree, False)]
    while stack:
        node, expanded = stack.pop()
        match node:
            case Leaf(id=leaf_id):
                done.append(Leaf(leaf_id, output(node)))
            case Split(test=test) if expanded:
                other, then = done.pop(), done.pop()
                done.append(Split(test, then, other))
            case Split(then=then, other=other):
                stack.extend(((node, True), (other, False), (then, False)))
            case _:
                raise TypeError(f"not a tree node: {type(node).__name__}")
    return done[0]
