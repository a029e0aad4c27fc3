"""Metrics per fold and the worst-fold aggregation of thesis Algorithm 7."""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.errors import ConfigError
from dtcc.kinds.tabular.objectives import Data, Objective, aggregate, fold_scores, metric_value

CLASSES = np.array([0, 0, 1, 1, 2, 2, 0, 1], dtype=np.int64)
DATA = Data(CLASSES, CLASSES.astype(np.float64),
            {"exam": np.array([0, 0, 0, 1, 1, 1, 2, 2], dtype=np.int64)}, 3)
PRED = np.array([0, 1, 1, 1, 2, 0, 0, 0], dtype=np.float64)
ALL = np.arange(8, dtype=np.int64)


def value(objective: Objective, rows: np.ndarray = ALL) -> float:
    return metric_value(objective, DATA, rows, PRED, PRED, 17.8)


def test_metrics_by_hand() -> None:
    assert value(Objective("a", "accuracy")) == 5 / 8
    # recalls: class 0: 2/3, class 1: 2/3, class 2: 1/2
    assert value(Objective("b", "balanced_accuracy")) == pytest.approx((2 / 3 + 2 / 3 + 1 / 2) / 3)
    assert value(Objective("m", "mse")) == (0 + 1 + 0 + 0 + 0 + 4 + 0 + 1) / 8
    assert value(Objective("c", "complexity")) == 17.8


def test_threshold_agreement_and_sums() -> None:
    # value > 0.5: truth [F F T T T T F T], pred [F T T T T F F F] -> 5 of 8 agree
    assert value(Objective("p", "agreement", threshold=0.5)) == 5 / 8
    # summed by exam: truth [1, 5, 1], pred [2, 3, 0]; > 2: [F T F] vs [F T F]
    assert value(Objective("p", "agreement", threshold=2.0, sum_by="exam")) == 1.0
    assert value(Objective("e", "mse", sum_by="exam")) == (1 + 4 + 1) / 3


def test_worst_fold_takes_the_worst_value_of_each_metric() -> None:
    folds = [np.array([0, 1, 2, 3]), np.array([4, 5, 6, 7])]
    objectives = [Objective("acc", "accuracy"), Objective("mse", "mse")]
    scores = fold_scores(objectives, DATA, folds, PRED, PRED, 0.0)
    # accuracy: 3/4 and 2/4; mse: 1/4 and 5/4 (signed: -1/4, -5/4)
    assert scores.tolist() == [[0.75, 0.5], [-0.25, -1.25]]
    assert aggregate(scores, "worst").tolist() == [0.5, -1.25]
    assert aggregate(scores, "mean").tolist() == [0.625, -0.75]
    assert objectives[1].raw(-1.25) == 1.25


def test_bad_objectives() -> None:
    with pytest.raises(ConfigError, match="unknown metric 'f1'"):
        Objective("x", "f1")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="sum_by"):
        Objective("x", "accuracy", sum_by="exam")
