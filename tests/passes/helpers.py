"""Test-side judgement of the passes' float contract, on top of the reference interpreter."""

from __future__ import annotations

from collections.abc import Sequence

from dtcc.ir.interpret import evaluate
from dtcc.ir.nodes import Tree
from dtcc.ir.walk import splits


def near_threshold(obs: Sequence[float], *trees: Tree) -> bool:
    """Whether some test of the trees is within rounding distance of its threshold at obs.

    The algebra/deadcode contracts exempt such inputs (float reassociation can flip them).
    """
    for tree in trees:
        for split in splits(tree):
            a, b = evaluate(split.test.left, obs), evaluate(split.test.right, obs)
            if a != a or b != b or abs(a - b) == float("inf"):
                continue
            if abs(a - b) <= 1e-7 * (1.0 + abs(a) + abs(b)):
                return True
    return False
