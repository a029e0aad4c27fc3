"""Assign rows to k folds, seeded: stratified by class, or grouped by a column.

The thesis (chapter 7.2) splits its videos into 5 folds keeping every patient's rows in one
fold, trains on 4 and tests on the fifth; a row that leaks across folds would let the search
see the test patients. Grouped folds therefore assign whole groups; without groups,
classification folds are stratified so each fold sees every class in about the table's
proportions (a worst-fold fitness would otherwise punish an unlucky split, not the tree).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import DtccError

__all__ = ["assign_folds"]

FoldIds = NDArray[np.int64]


def assign_folds(n_rows: int, k: int, rng: np.random.Generator,
                 groups: Sequence[str] | None = None,
                 strata: NDArray[np.int64] | None = None) -> FoldIds:
    """Fold index in ``[0, k)`` for every row.

    Args:
        n_rows: Number of rows.
        k: Number of folds (at least 2).
        rng: The generator of the split (the run derives it from its seed).
        groups: One group name per row; equal names go to the same fold. Groups are
            shuffled, then placed largest first into the fold with the fewest rows, so
            folds are balanced in rows as far as the groups allow.
        strata: Class index per row for a stratified split (ignored when grouped).

    Raises:
        DtccError: Fewer rows (or groups) than folds.
    """
    if k < 2:
        raise DtccError("task.folds", f"need at least 2 folds, got {k}")
    if groups is not None:
        return _grouped(list(groups), k, rng)
    if n_rows < k:
        raise DtccError("task.folds", f"{k} folds need at least {k} rows, the table has {n_rows}")
    folds = np.empty(n_rows, dtype=np.int64)
    classes = strata if strata is not None else np.zeros(n_rows, dtype=np.int64)
    offset = 0
    for value in np.unique(classes):
        rows = np.flatnonzero(classes == value)
        rows = rows[rng.permutation(rows.size)]
        folds[rows] = (offset + np.arange(rows.size)) % k
        offset = (offset + rows.size) % k
    return folds


def _grouped(groups: list[str], k: int, rng: np.random.Generator) -> FoldIds:
    names, inverse, sizes = np.unique(np.array(groups, dtype=object), return_inverse=True,
                                      return_counts=True)
    if names.size < k:
        raise DtccError("task.group_by", f"{k} folds need at least {k} groups, the table "
                        f"has {names.size}")
    order = rng.permutation(names.size)
    order = order[np.argsort(-sizes[order], kind="stable")]
    fold_of_group = np.empty(names.size, dtype=np.int64)
    load = np.zeros(k, dtype=np.int64)
    for g in order.tolist():
        target = int(np.argmin(load))  # first fold with the fewest rows
        fold_of_group[g] = target
        load[target] += sizes[g]
    folds: FoldIds = fold_of_group[inverse.reshape(-1)]
    return folds
