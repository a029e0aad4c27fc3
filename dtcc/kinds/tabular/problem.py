"""A table made ready for the search: folds, the held-out test fold, scaling, truth arrays.

Everything the search may look at is computed from the training folds only: the min-max
ranges of the features (so the tree's constants mean the same on any later table) and the
fold scores. The test fold is split off first and only ``finish`` reads it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import DtccError
from dtcc.ir import parse
from dtcc.ir.features import stage_for
from dtcc.ir.limits import DepthError
from dtcc.ir.nodes import Tree
from dtcc.ir.program import InputSpec
from dtcc.kinds.tabular.config import TabularConfig
from dtcc.kinds.tabular.data import Table, class_order, read_csv
from dtcc.kinds.tabular.folds import assign_folds
from dtcc.kinds.tabular.objectives import NO_SCORE, Data, aggregate, fold_scores
from dtcc.kinds.tabular.vector import leaf_ids, predict
from dtcc.metrics import complexity
from dtcc.passes import merge
from dtcc.run.seeds import key
from dtcc.tasks.tabular import TabularTask, input_names

__all__ = ["FOLD_SPAWN_KEY", "TableEvaluator", "Part", "Prepared", "encode", "numeric_predictions",
           "prepare"]

FOLD_SPAWN_KEY = key("folds")
"""``SeedSequence(seed, spawn_key=(3,))`` draws the folds; GE uses ``(0, generation)``."""

Floats = NDArray[np.float64]
Ints = NDArray[np.int64]


@dataclass(frozen=True)
class Part:
    """Some rows of the table: scaled features and truth."""

    x: Floats
    """Min-max scaled features (the tree's inputs)."""
    data: Data
    rows: Ints
    """Their row indices in the table."""


@dataclass(frozen=True)
class Prepared:
    """The table split for a run: training part with its folds, test part, the task."""

    table: Table
    task: TabularTask
    train: Part
    test: Part
    folds: tuple[Ints, ...]
    """Index arrays into ``train`` rows, one per training fold."""
    fold_of_row: Ints
    """The fold index of every table row (the test fold is ``task.test_fold``)."""


def _values(labels: tuple[str, ...], classes: tuple[str, ...]) -> tuple[Ints, Floats]:
    index = {label: k for k, label in enumerate(classes)}
    ids = np.array([index[label] for label in labels], dtype=np.int64)
    numeric = all(_is_number(c) for c in classes)
    per_class = np.array([float(c) if numeric else float(k) for k, c in enumerate(classes)])
    return ids, per_class[ids]


def _is_number(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def encode(table: Table, classes: tuple[str, ...], sums: tuple[str, ...] = (),
           sum_columns: dict[str, tuple[str, ...]] | None = None) -> Data:
    """Truth arrays of a whole table (``classes`` empty: regression)."""
    if classes:
        ids, values = _values(table.labels, classes)
    else:
        ids = np.zeros(table.rows, dtype=np.int64)
        values = np.array([float(v) for v in table.labels], dtype=np.float64)
    groups: dict[str, Ints] = {}
    for name in sums:
        column = (sum_columns or {})[name]
        _, inverse = np.unique(np.array(column, dtype=object), return_inverse=True)
        groups[name] = inverse.reshape(-1).astype(np.int64)
    return Data(ids, values, groups, len(classes))


def _subset(data: Data, rows: Ints) -> Data:
    return Data(data.classes[rows], data.values[rows],
                {k: v[rows] for k, v in data.sums.items()}, data.n_classes)


def _ranges(x: Floats, names: tuple[str, ...], source: str) -> tuple[list[float], list[float]]:
    """Training minimum and maximum per column; a constant column gets a unit span."""
    lows, highs = [], []
    for j, name in enumerate(names):
        column = x[:, j][~np.isnan(x[:, j])]
        if column.size == 0:
            raise DtccError(source, f"feature {name!r} has no value in the training folds")
        low, high = float(column.min()), float(column.max())
        lows.append(low)
        highs.append(high if high > low else low + 1.0)
    return lows, highs


def _read(config: TabularConfig) -> Table:
    task = config.task
    return read_csv(config.data_path, task.target, task.features, task.group_by, task.problem)


def _extra_columns(config: TabularConfig, table: Table) -> dict[str, tuple[str, ...]]:
    """Columns the objectives sum by: the group column, or a feature column's values."""
    found: dict[str, tuple[str, ...]] = {}
    for objective in config.objectives:
        name = objective.sum_by
        if not name:
            continue
        if name == config.task.group_by and table.groups is not None:
            found[name] = table.groups
        elif name in table.features:
            j = table.features.index(name)
            found[name] = tuple(repr(float(v)) for v in table.x[:, j])
        else:
            raise DtccError(f"objectives.{objective.name}.sum_by", f"{name!r} must be the "
                            "group_by column or a feature column")
    return found


def prepare(config: TabularConfig) -> Prepared:
    """Load the table, split folds from the run's seed, scale from the training rows.

    Raises:
        DtccError: the table cannot be read, has too few rows or groups for the folds, or a
            class of a classification table has a single label.
    """
    table = _read(config)
    classes = class_order(table.labels) if config.task.problem == "classification" else ()
    if config.task.problem == "classification" and len(classes) < 2:
        raise DtccError(table.source, f"target {table.target!r} has a single class")
    extra = _extra_columns(config, table)
    data = encode(table, classes, tuple(extra), extra)
    rng = np.random.default_rng(np.random.SeedSequence(config.run.seed,
                                                       spawn_key=FOLD_SPAWN_KEY))
    strata = data.classes if classes else None
    fold_of_row = assign_folds(table.rows, config.task.folds, rng, table.groups, strata)
    test_mask = fold_of_row == config.task.test_fold
    train_rows, test_rows = np.flatnonzero(~test_mask), np.flatnonzero(test_mask)
    lows, highs = _ranges(table.x[train_rows], table.features, table.source)
    names = input_names(table.features)
    inputs = tuple(InputSpec(n, label, "", lo, hi)
                   for n, label, lo, hi in zip(names, table.features, lows, highs, strict=True))
    dataset = config.task.id or Path(table.source).stem
    task = TabularTask(f"{dataset}:{table.target}", inputs, config.task.problem, classes)
    scaled = stage_for("minmax", inputs).vector(inputs, table.x)
    train_folds = fold_of_row[train_rows]
    folds = tuple(np.flatnonzero(train_folds == f).astype(np.int64)
                  for f in range(config.task.folds) if f != config.task.test_fold)
    return Prepared(table, task,
                    Part(scaled[train_rows], _subset(data, train_rows), train_rows),
                    Part(scaled[test_rows], _subset(data, test_rows), test_rows),
                    folds, fold_of_row)


class TableEvaluator:
    """Phenotype text → signed, fold-aggregated objective scores (one worker's state)."""

    def __init__(self, config: TabularConfig, prepared: Prepared) -> None:
        """Keep what scoring needs; nothing here draws random numbers."""
        self.objectives = config.objectives
        self.how = config.fitness.aggregate
        self.prepared = prepared

    def tree(self, phenotype: str) -> Tree:
        """Parse and type-check a phenotype against the task."""
        try:
            return parse(phenotype, self.prepared.task.signature)
        except DepthError:
            raise
        except DtccError as exc:
            raise DtccError("grammar", f"produced a phenotype the policy DSL rejects: {exc}"
                            ) from exc

    def __call__(self, phenotype: str | None) -> tuple[float, ...]:
        """Aggregated signed scores, or ``NO_SCORE`` for every objective without a tree."""
        if phenotype is None:
            return tuple(NO_SCORE for _ in self.objectives)
        try:
            tree = self.tree(phenotype)
        except DepthError:  # deeper than dtcc.ir.limits: invalid, as an unmappable genotype
            return tuple(NO_SCORE for _ in self.objectives)
        part = self.prepared.train
        pred = predict(tree, leaf_ids(tree, part.x))
        scores = fold_scores(self.objectives, part.data, self.prepared.folds, pred,
                             numeric_predictions(pred, self.prepared.task), _m(tree))
        return tuple(float(v) for v in aggregate(scores, self.how))


def _m(tree: Tree) -> float:
    """M of the tree after merging splits whose sides decide alike (same decisions)."""
    return complexity(merge(tree))


def numeric_predictions(pred: Floats, task: TabularTask) -> Floats:
    """Predicted numeric values: a class's number (as in ``encode``) or the value itself."""
    if not task.classes:
        return pred
    numeric = all(_is_number(c) for c in task.classes)
    per_class = np.array([float(c) if numeric else float(k)
                          for k, c in enumerate(task.classes)])
    values: Floats = per_class[pred.astype(np.int64)]
    return values
