"""Folds: seeded, balanced, stratified by class, and grouped folds keep groups together."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.errors import DtccError
from dtcc.kinds.tabular.folds import assign_folds


def rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(0, 12), min_size=5, max_size=120), st.integers(2, 5),
       st.integers(0, 10))
def test_grouped_folds_keep_each_group_in_one_fold(groups: list[int], k: int, seed: int) -> None:
    names = [f"g{g}" for g in groups]
    if len(set(names)) < k:
        with pytest.raises(DtccError, match="groups"):
            assign_folds(len(names), k, rng(seed), names)
        return
    folds = assign_folds(len(names), k, rng(seed), names)
    for name in set(names):
        assert len({int(f) for f, n in zip(folds, names, strict=True) if n == name}) == 1
    assert set(folds.tolist()) == set(range(k))  # every fold gets a group


def test_stratified_folds_balance_rows_and_classes() -> None:
    strata = np.array([0] * 50 + [1] * 30 + [2] * 20, dtype=np.int64)
    folds = assign_folds(100, 5, rng(), strata=strata)
    assert np.bincount(folds).tolist() == [20] * 5
    for c, total in [(0, 50), (1, 30), (2, 20)]:
        assert np.bincount(folds[strata == c], minlength=5).tolist() == [total // 5] * 5


def test_folds_depend_on_the_seed_only() -> None:
    a = assign_folds(60, 4, rng(1))
    assert np.array_equal(a, assign_folds(60, 4, rng(1)))
    assert not np.array_equal(a, assign_folds(60, 4, rng(2)))


def test_too_few_rows() -> None:
    with pytest.raises(DtccError, match="5 folds need at least 5 rows"):
        assign_folds(3, 5, rng())
