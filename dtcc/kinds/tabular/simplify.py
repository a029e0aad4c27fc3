"""``dtcc simplify`` for tabular policies: the proven passes, checked row by row on the table.

A table has no environment to replay, so the empirical visit pruning of
``dtcc.passes.simplify`` does not apply; what remains is proven, and every row of a given
CSV is checked to keep its decision.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from dtcc.ir.walk import leaves, splits
from dtcc.kinds.tabular.build import score_policy
from dtcc.kinds.tabular.data import read_csv
from dtcc.kinds.tabular.vector import predict, program_leaf_ids
from dtcc.passes.simplify import PROVEN, Figures, Simplified, action_of, proven, resolved
from dtcc.policy import LeafStats, Policy
from dtcc.tasks.tabular import Problem

__all__ = ["simplify_table"]


def simplify_table(policy: Policy, data: str | Path | None = None) -> Simplified:
    """The proven passes on a tabular policy; no environment, so no visit pruning.

    The passes keep every decision, so the policy's held-out scores stay exact. Leaves are
    renumbered, so the per-leaf training row counts cannot be carried over: the leaf table
    keeps each leaf's class only. With ``data`` (a CSV table), the tree is scored before and
    after on every row (``Figures.test_mean``: accuracy, or MSE for regression) and every
    row's decision is checked to be unchanged.
    """
    policy = resolved(policy)
    tree = policy.program.tree
    final = proven(tree, None)
    program = replace(policy.program, tree=final)
    table = {leaf.id: LeafStats(action=action_of(leaf.output)) for leaf in leaves(final)}
    done = tuple(policy.provenance.get("passes") or ()) + PROVEN
    result = replace(policy.with_tree(program, passes=list(done)), leaves=table)
    before = after = None
    if data is not None:
        before, after = _table_score(policy, data), _table_score(result, data)
        _same_decisions(policy, result, data)
    return Simplified(result, Figures.of(tree, before), Figures.of(final, after),
                      len(splits(tree)) - len(splits(final)), 0, done)


def _table_score(policy: Policy, data: str | Path) -> float | None:
    scores = score_policy(policy, data)
    value = scores.get("accuracy", scores.get("mse"))
    return float(value) if isinstance(value, float) and math.isfinite(value) else None


def _same_decisions(old: Policy, new: Policy, data: str | Path) -> None:
    """Every row of ``data`` gets the same output from both trees (else a dtcc bug)."""
    program = old.program
    features = [spec.label or spec.name for spec in program.inputs]
    problem: Problem = "regression" if program.outputs.kind == "regression" else "classification"
    rows = read_csv(data, program.task_id.rpartition(":")[2], features, "", problem).x
    before = predict(program.tree, program_leaf_ids(program, rows))
    after = predict(new.program.tree, program_leaf_ids(new.program, rows))
    if not np.array_equal(before, after):
        raise AssertionError("a proven pass changed a decision on the table (a dtcc bug)")
