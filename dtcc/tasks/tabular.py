"""Tabular tasks: what a table's columns mean to a tree, and how its leaves read back.

A gymnasium task is an environment; a tabular task is a table with named feature columns and
one target column (thesis chapter 7.2). Classification maps each distinct label to a class
``action(k)`` leaf, keeping the label's text as the class name; regression trees end in
``value(v)`` leaves. The tree reads the features min-max scaled to the training data's range
(the thesis grammar's constants lie in [0, 1]), which is the existing ``minmax`` feature
stage, so the emitters and the reference semantics need nothing new.

Column names become identifiers that reach generated code, so they are made safe here once
(``mean radius`` → ``mean_radius``), keeping the original text as the input's label.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final, Literal, TypeAlias

from dtcc.errors import DtccError
from dtcc.ir.features import minmax_range_ok
from dtcc.ir.identifiers import C_RESERVED, PYTHON_RESERVED
from dtcc.ir.nodes import Tree
from dtcc.ir.program import Features, InputSpec, Outputs, Program, Signature

__all__ = ["PROBLEMS", "Problem", "TabularTask", "input_names"]

Problem: TypeAlias = Literal["classification", "regression"]
PROBLEMS: Final = ("classification", "regression")
_UNSAFE: Final = re.compile(r"[^A-Za-z0-9_]+")
# Names the generated classifier code uses itself (its argument, its function names).
_TABULAR_RESERVED: Final = frozenset({"x", "predict", "CLASSES"})


def input_names(columns: Sequence[str]) -> tuple[str, ...]:
    """Identifiers for column names: safe in Python and C, distinct, close to the text.

    Runs of other characters become ``_``; a name that starts with a digit or ``_`` gets an
    ``f_`` prefix (C reserves leading underscores); a reserved or repeated name gets ``_2``,
    ``_3``… appended.
    """
    taken = set(C_RESERVED | PYTHON_RESERVED | _TABULAR_RESERVED)
    found: list[str] = []
    for column in columns:
        base = _UNSAFE.sub("_", column.strip()).strip("_") or "column"
        if base[0].isdigit() or base.startswith("_"):
            base = f"f_{base}"
        name, n = base, 1
        while name in taken or name.lower().startswith("dtcc_"):
            n += 1
            name = f"{base}_{n}"
        taken.add(name)
        found.append(name)
    return tuple(found)


@dataclass(frozen=True, slots=True)
class TabularTask:
    """A table as dtcc sees it: inputs with training ranges, and the target's meaning.

    Attributes:
        id: ``DATASET:TARGET`` (the data file's stem and the target column), so a policy
            names the column ``dtcc test`` reads its labels from.
        inputs: One spec per feature column: a safe identifier, the column name as label,
            and the training data's minimum and maximum as the min-max range.
        problem: ``classification`` or ``regression``.
        classes: The class labels in class-index order (empty for regression).
    """

    id: str
    inputs: tuple[InputSpec, ...]
    problem: Problem = "classification"
    classes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.problem not in PROBLEMS:
            raise DtccError(f"task {self.id}", f"unknown problem {self.problem!r}")
        if self.problem == "classification" and len(self.classes) < 2:
            raise DtccError(f"task {self.id}", "classification needs at least two classes")
        for spec in self.inputs:
            if not minmax_range_ok(spec.low, spec.high):
                raise DtccError(f"task {self.id}", f"input {spec.name!r} needs a finite "
                                "range with low < high for min-max scaling")

    @property
    def target(self) -> str:
        """The target column's name (the part of ``id`` after the last ``:``)."""
        return self.id.rpartition(":")[2]

    @property
    def kind(self) -> str:
        """The policy file's ``task.kind``."""
        return "tabular"

    @property
    def n_inputs(self) -> int:
        """Number of feature columns the tree may read."""
        return len(self.inputs)

    @property
    def n_classes(self) -> int:
        """Number of class labels (0 for regression)."""
        return len(self.classes)

    @property
    def outputs(self) -> Outputs:
        """Class labels as names, or a regression output."""
        if self.problem == "regression":
            return Outputs("regression")
        return Outputs("classes", self.classes)

    @property
    def signature(self) -> Signature:
        """What the parser and type checker need."""
        return Signature(tuple(s.name for s in self.inputs), self.outputs.kind, self.n_classes)

    @property
    def bindings(self) -> dict[str, int]:
        """``GE_RANGE`` values a grammar may name (``n_inputs``, ``n_classes``)."""
        return {"n_inputs": self.n_inputs, "n_classes": self.n_classes,
                "n_actions": self.n_classes}

    def program(self, tree: Tree) -> Program:
        """The complete program of a tree over this table (min-max features)."""
        return Program(inputs=self.inputs, tree=tree, outputs=self.outputs,
                       features=Features("minmax"), task_id=self.id, task_kind=self.kind)
