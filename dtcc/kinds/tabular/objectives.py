"""Fitness on tables: metrics per fold, aggregated by the worst fold or the mean.

Thesis Algorithm 7 computes each metric on every training fold and keeps the *worst* value
(max for an error, min for an agreement), so a tree is only as good as the fold it handles
worst; the mean is the usual alternative. Metrics are signed internally so that higher is
always better (an error ``e`` is scored ``-e``); NSGA-II and the single-objective selection
then never need to know which way an objective points.

Metrics:

- ``accuracy``, ``balanced_accuracy`` (mean recall over the classes present in the fold);
- ``mse`` on the target's numeric value (a class label's number when every label is one,
  else its index; the thesis' video-level MSE);
- ``agreement``: the share of rows where truth and prediction fall on the same side of a
  user-named ``threshold`` (``value > threshold``), the thesis' prognostic agreement;
- ``mse`` and ``agreement`` with ``sum_by``: first sum truth and prediction over the rows of
  each value of that column (the thesis' exam-level scores sum 14 videos per exam);
- ``complexity``: the tree's M (eq. 3.4), to be minimised; the same on every fold.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final, Literal, TypeAlias

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import ConfigError

__all__ = ["NO_SCORE", "METRICS", "Data", "Objective", "aggregate", "fold_scores",
           "metric_value"]

MetricName: TypeAlias = Literal["accuracy", "balanced_accuracy", "mse", "agreement",
                                "complexity"]
METRICS: Final = ("accuracy", "balanced_accuracy", "mse", "agreement", "complexity")
_MAXIMISED: Final = frozenset({"accuracy", "balanced_accuracy", "agreement"})
NO_SCORE: Final = -1e300
"""Signed score of an invalid genotype: below any real score, and finite for JSON.

Not the episode kinds' ``INVALID_FITNESS`` (−1000, the thesis' value): a table's signed
objectives (−MSE, −M) reach far below −1000, so an objective vector needs a floor no real
score can meet."""

Floats = NDArray[np.float64]
Ints = NDArray[np.int64]


@dataclass(frozen=True)
class Objective:
    """One named objective of the search."""

    name: str
    """What logs, the Pareto plot and ``fitness.select`` call it."""
    metric: MetricName = "accuracy"
    """One of ``METRICS``."""
    threshold: float = 0.0
    """For ``agreement``: both sides compare ``value > threshold``."""
    sum_by: str = ""
    """For ``mse``/``agreement``: a column whose rows are summed first ("" for none)."""

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ConfigError("objectives.name", f"{self.name!r} is not an identifier")
        if self.metric not in METRICS:
            known = ", ".join(METRICS)
            raise ConfigError(f"objectives.{self.name}.metric",
                              f"unknown metric {self.metric!r} (known: {known})")
        if self.sum_by and self.metric not in ("mse", "agreement"):
            raise ConfigError(f"objectives.{self.name}.sum_by",
                              "only mse and agreement can sum over a column")

    @property
    def maximised(self) -> bool:
        """Whether larger raw values are better."""
        return self.metric in _MAXIMISED

    def signed(self, value: float) -> float:
        """The raw value in higher-is-better form."""
        return value if self.maximised else -value

    def raw(self, signed: float) -> float:
        """Inverse of ``signed``."""
        return signed if self.maximised else -signed


@dataclass(frozen=True)
class Data:
    """What scoring needs of a set of rows: truth, numeric truth, groups to sum by."""

    classes: Ints
    """Class index per row (regression: zeros)."""
    values: Floats
    """Numeric target per row (a label's number, its index, or the regression target)."""
    sums: dict[str, Ints]
    """Per ``sum_by`` column: a group index per row."""
    n_classes: int


def _accuracy(data: Data, rows: Ints, pred: Floats) -> float:
    return float(np.mean(pred[rows] == data.classes[rows]))


def _balanced(data: Data, rows: Ints, pred: Floats) -> float:
    truth = data.classes[rows]
    hits = pred[rows] == truth
    present = np.bincount(truth, minlength=data.n_classes)
    correct = np.bincount(truth, weights=hits.astype(np.float64), minlength=data.n_classes)
    seen = present > 0
    return float(np.mean(correct[seen] / present[seen]))


def _summed(data: Data, objective: Objective, rows: Ints,
            truth: Floats, guess: Floats) -> tuple[Floats, Floats]:
    if not objective.sum_by:
        return truth, guess
    _, groups = np.unique(data.sums[objective.sum_by][rows], return_inverse=True)
    groups = groups.reshape(-1)
    summed_truth: Floats = np.bincount(groups, weights=truth).astype(np.float64)
    summed_guess: Floats = np.bincount(groups, weights=guess).astype(np.float64)
    return summed_truth, summed_guess


def metric_value(objective: Objective, data: Data, rows: Ints, pred: Floats,
                 pred_values: Floats, m: float) -> float:
    """The raw value of one objective on ``rows`` (predictions are for every row).

    Args:
        objective: What to compute.
        data: The table's truth.
        rows: The rows of this fold.
        pred: Predicted class index per row (regression: the predicted value).
        pred_values: Predicted numeric value per row (for mse and agreement).
        m: The tree's complexity M.
    """
    match objective.metric:
        case "accuracy":
            return _accuracy(data, rows, pred)
        case "balanced_accuracy":
            return _balanced(data, rows, pred)
        case "mse":
            truth, guess = _summed(data, objective, rows, data.values[rows], pred_values[rows])
            return float(np.mean((truth - guess) ** 2))
        case "agreement":
            truth, guess = _summed(data, objective, rows, data.values[rows], pred_values[rows])
            t = objective.threshold
            return float(np.mean((truth > t) == (guess > t)))
        case "complexity":
            return m
        case other:
            raise ConfigError("objectives.metric", f"unknown metric {other!r}")


def fold_scores(objectives: Sequence[Objective], data: Data, folds: Sequence[Ints],
                pred: Floats, pred_values: Floats, m: float) -> Floats:
    """Signed scores, shape ``(objectives, folds)``."""
    scores = np.empty((len(objectives), len(folds)), dtype=np.float64)
    for i, objective in enumerate(objectives):
        for j, rows in enumerate(folds):
            value = metric_value(objective, data, rows, pred, pred_values, m)
            scores[i, j] = objective.signed(value) if math.isfinite(value) else NO_SCORE
    return scores


def aggregate(scores: Floats, how: Literal["worst", "mean"]) -> Floats:
    """One signed score per objective: the worst fold (Algorithm 7) or the mean."""
    match how:
        case "worst":
            worst: Floats = scores.min(axis=1)
            return worst
        case "mean":
            mean: Floats = scores.mean(axis=1)
            return mean
        case _:
            raise ConfigError("fitness.aggregate", f"unknown aggregation {how!r}")
