"""Trees to policy files, and policies scored on a table (what ``dtcc test --data`` prints).

A tabular policy is an ordinary ``dtcc.policy/1`` document with ``task.kind = "tabular"``:
class labels are the outputs' names, features the min-max stage over the training ranges.
The leaf table records, per leaf, what the training rows that reach it were: ``visits`` is
the count of each class (one entry per class, in class order), ``q`` their shares, and
``coverage`` the leaf's share of all training rows, which the rule sheet prints as the
thesis' per-leaf class histograms (Figures 7.9–7.15) do.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dtcc import __version__
from dtcc.errors import DtccError
from dtcc.grammar import Grammar
from dtcc.ir.nodes import Tree
from dtcc.ir.walk import leaves
from dtcc.kinds.tabular.data import class_order, read_csv
from dtcc.kinds.tabular.objectives import Data
from dtcc.kinds.tabular.vector import leaf_ids, predict, program_leaf_ids
from dtcc.metrics import summary
from dtcc.policy import LeafStats, Policy
from dtcc.provenance import portable_command
from dtcc.tasks.tabular import Problem, TabularTask

__all__ = ["leaf_table", "make_policy", "score_policy", "table_metrics"]

Floats = NDArray[np.float64]
Ints = NDArray[np.int64]


def leaf_table(tree: Tree, x: Floats, data: Data) -> dict[int, LeafStats]:
    """Per-leaf class counts (``visits``), shares (``q``) and coverage on rows ``x``."""
    ids = leaf_ids(tree, x)
    total = max(int(ids.size), 1)
    table: dict[int, LeafStats] = {}
    for leaf in leaves(tree):
        mine = ids == leaf.id
        count = int(mine.sum())
        k = getattr(leaf.output, "k", None)
        if data.n_classes:
            counts = np.bincount(data.classes[mine], minlength=data.n_classes)
            shares = tuple(float(c) / count if count else 0.0 for c in counts.tolist())
            table[leaf.id] = LeafStats(action=k, q=shares, visits=tuple(counts.tolist()),
                                       coverage=count / total)
        else:
            table[leaf.id] = LeafStats(visits=(count,), q=(_mean(data.values[mine]),),
                                       coverage=count / total)
    return table


def _mean(values: Floats) -> float:
    return float(values.mean()) if values.size else 0.0


def table_metrics(tree: Tree, x: Floats, data: Data) -> dict[str, float | int]:
    """Accuracy, balanced accuracy and rows (classification) or MSE and rows, on ``x``."""
    ids = leaf_ids(tree, x)
    pred = predict(tree, ids)
    rows = int(ids.size)
    if not data.n_classes:
        mse = float(np.mean((pred - data.values) ** 2)) if rows else math.nan
        return {"mse": mse, "rows": rows}
    hits = pred == data.classes
    present = np.bincount(data.classes, minlength=data.n_classes)
    correct = np.bincount(data.classes, weights=hits.astype(np.float64),
                          minlength=data.n_classes)
    seen = present > 0
    return {"accuracy": float(hits.mean()) if rows else math.nan,
            "balanced_accuracy": float(np.mean(correct[seen] / present[seen])) if rows
            else math.nan,
            "rows": rows}


def make_policy(task: TabularTask, tree: Tree, grammar: Grammar, *, train: tuple[Floats, Data],
                genotype: list[int], phenotype: str, seed: int, generation: int,
                metrics: dict[str, Any], passes: list[str], command: str = "") -> Policy:
    """A policy document of ``tree`` with its training leaf table and given scores."""
    program = task.program(tree)
    structure = summary(tree)
    return Policy(
        program=program, leaves=leaf_table(tree, *train),
        metrics={**metrics, "complexity_M": structure["complexity_M"],
                 "depth": structure["depth"], "splits": structure["splits"],
                 "leaves": structure["leaves"]},
        # The grammar file the run wrote, named relative to the run directory so that two
        # runs of one configuration give identical files; its hash pins the exact text.
        provenance={"dtcc_version": __version__, "grammar": Path(str(grammar.path)).name,
                    "grammar_sha256": grammar.sha256, "phenotype": phenotype,
                    "genotype": genotype, "seed": seed, "generation": generation,
                    "passes": passes,
                    "command": command or portable_command(sys.argv[1:])})


def score_policy(policy: Policy, data: str | Path, target: str | None = None) -> dict[str, Any]:
    """Score a tabular policy on a CSV table: what ``dtcc test POLICY --data FILE`` reports.

    Feature columns are found by the inputs' labels (the original column names); the target
    column is ``target`` or, by default, the one the task id ``NAME:TARGET`` names. Every
    label must be one of the policy's classes (a table may lack some of them): a table
    labelled otherwise (relabelled ``0/1/2``, a renamed class) has no honest score.

    Returns:
        ``accuracy``, ``balanced_accuracy`` and ``rows`` for a classifier; ``mse`` and
        ``rows`` for a regression tree.

    Raises:
        DtccError: not a tabular policy, the table lacks a column the policy reads, has a
            missing cell, or has labels that are not the policy's classes.
    """
    program = policy.program
    if program.task_kind != "tabular":
        raise DtccError("--data", f"needs a tabular policy, this one is {program.task_kind!r}")
    column = target or program.task_id.rpartition(":")[2]
    features = [spec.label or spec.name for spec in program.inputs]
    problem: Problem = ("regression" if program.outputs.kind == "regression"
                        else "classification")
    table = read_csv(data, column, features, "", problem)
    ids = program_leaf_ids(program, table.x)
    pred = predict(program.tree, ids)
    if problem == "regression":
        truth = np.array([float(v) for v in table.labels])
        return {"mse": float(np.mean((pred - truth) ** 2)), "rows": table.rows}
    index = {name: k for k, name in enumerate(program.outputs.names)}
    _check_labels(table.labels, index, str(data))
    classes = np.array([index[label] for label in table.labels], dtype=np.int64)
    hits = pred == classes
    return {**_class_scores(hits, classes, hits, len(index)), "rows": table.rows}


def _check_labels(labels: tuple[str, ...], index: dict[str, int], where: str) -> None:
    """One line when some rows' labels are not the policy's classes."""
    unknown = [label for label in labels if label not in index]
    if not unknown:
        return
    distinct = class_order(unknown)
    shown = ", ".join(repr(label) for label in distinct[:6]) + (", …" if len(distinct) > 6
                                                                  else "")
    raise DtccError(where, f"{len(unknown)} rows have labels the policy does not know "
                    f"({shown}); its classes are {', '.join(index)}: give a table labelled "
                    "as the policy's training table was")


def _class_scores(hits: NDArray[np.bool_], known_classes: Ints, known_hits: NDArray[np.bool_],
                  n_classes: int) -> dict[str, float]:
    present = np.bincount(known_classes, minlength=n_classes)
    correct = np.bincount(known_classes, weights=known_hits.astype(np.float64),
                          minlength=n_classes)
    seen = present > 0
    balanced = float(np.mean(correct[seen] / present[seen])) if seen.any() else math.nan
    return {"accuracy": float(hits.mean()) if hits.size else math.nan,
            "balanced_accuracy": balanced}
