"""Visit pruning (thesis 3.2, "Simplification of the DTs"): drop what the policy never uses.

The trained tree is run greedily for N test episodes while each leaf counts the steps on
which it fired; a subtree's visits are the sum over its leaves. A split one of whose
children was never reached is replaced by the other child. Unlike the proof-based passes,
this one is empirical: the decision is unchanged on every state the test episodes visited
(each visited state follows the same path, now with fewer tests) but may change on states
never seen — which is why the coverage it returns should be shown to the reviewer.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from dtcc.errors import DtccError
from dtcc.ir.nodes import Action, Leaf, Slot, Split, Tree
from dtcc.ir.program import Features
from dtcc.ir.walk import leaves, number_leaves

if TYPE_CHECKING:
    from dtcc.tasks import TaskSpec

__all__ = ["prune_unvisited", "visits"]


def visits(tree: Tree, task: TaskSpec, episodes: int, seed: int | np.random.SeedSequence,
           leaf_actions: Mapping[int, int] | None = None, *,
           features: Features | None = None,
           table: tuple[tuple[float, ...], ...] | None = None,
           backend: str = "auto") -> tuple[Tree, dict[int, float]]:
    """Prune never-visited branches after ``episodes`` greedy test episodes.

    Args:
        tree: A trained tree: every leaf ``Action(k)``, or ``Learned`` with its action in
            ``leaf_actions``.
        task: The task to run (discrete actions, or continuous with ``table``).
        episodes: Test episodes to count visits on (the thesis uses 100).
        seed: Root seed of the test episodes (the test stream, disjoint from training).
        leaf_actions: Greedy action per learned leaf id, if the tree still has learned leaves.
        features: The policy's feature stage (``minmax`` for the oblique grammars).
        table: A continuous policy's action table; its learned leaves resolve to ``Slot``s.
        backend: Where the episodes run (``auto``, ``native``, ``gymnasium``: same numbers).

    Returns:
        The pruned tree with leaves renumbered in pre-order and fixed outputs, and
        the share of test steps on which each leaf id of the new tree fired.

    Raises:
        DtccError: A learned leaf without an action in ``leaf_actions``.
    """
    # Imported here so that importing dtcc.passes does not import gymnasium.
    from dtcc.rl.backend import evaluate_greedy
    from dtcc.rl.fitness import resolve_leaves

    resolved = resolve_leaves(tree, leaf_actions, slots=table is not None)
    result = evaluate_greedy(resolved, None, task, episodes, seed, features=features,
                             table=table, backend=backend)
    pruned = number_leaves(prune_unvisited(resolved, result.leaf_visits))
    # Pre-order survives pruning, so the surviving leaves' counts line up with the new ids.
    kept = [count for count in _leaf_counts(resolved, result.leaf_visits) if count > 0]
    total = sum(kept)
    new_leaves = leaves(pruned)
    if len(new_leaves) != len(kept):  # only when nothing was visited at all
        return pruned, {leaf.id: 0.0 for leaf in new_leaves}
    return pruned, {leaf.id: count / total for leaf, count in zip(new_leaves, kept, strict=True)}


def _leaf_counts(tree: Tree, leaf_visits: Mapping[int, int]) -> list[int]:
    return [leaf_visits.get(leaf.id, 0) for leaf in leaves(tree)]


def prune_unvisited(tree: Tree, leaf_visits: Mapping[int, int]) -> Tree:
    """Replace each split with an unvisited child by its other child (ids not renumbered).

    A split neither of whose children was visited is kept as it is: there is no evidence
    for either side (this happens only if no step ran through it at all, e.g. the root of
    a tree that ran zero steps).
    """
    if not all(isinstance(leaf.output, Action | Slot) for leaf in leaves(tree)):
        raise DtccError("visits", "every leaf must have a fixed action (or slot) before "
                        "visit pruning")

    def visited(node: Tree) -> int:
        return sum(leaf_visits.get(leaf.id, 0) for leaf in leaves(node))

    def go(node: Tree) -> Tree:
        match node:
            case Leaf():
                return node
            case Split(test=test, then=then, other=other):
                then_seen, other_seen = visited(then) > 0, visited(other) > 0
                if then_seen and not other_seen:
                    return go(then)
                if other_seen and not then_seen:
                    return go(other)
                return Split(test, go(then), go(other))
            case _:
                raise TypeError(f"not a tree node: {type(node).__name__}")

    return go(tree)
