"""Read a CSV table into numpy arrays with the standard ``csv`` module (no pandas needed).

A table is a header row naming the columns, then one row per example. Feature cells must be
numbers; a missing one (an empty cell, ``nan``, ``NA``) is refused with its line, row and
column, since dtcc does not guess values (fill or drop such rows first: a NaN would quietly
take every tree's ``else`` branch). Target cells are labels (classification) or numbers
(regression); the optional group column holds any text (the thesis keeps each patient's
rows together). Every problem is one ``DtccError`` naming ``file:line`` and the column.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import DtccError
from dtcc.tasks.tabular import Problem

__all__ = ["Table", "class_order", "read_csv"]

_MISSING = frozenset({"", "nan", "NaN", "NAN", "NA"})


@dataclass(frozen=True)
class Table:
    """A loaded table: features as a float matrix, the target as text, optional groups.

    Attributes:
        source: The file it came from (for messages and task ids).
        features: Feature column names, in the order of ``x``'s columns.
        target: The target column's name.
        x: ``(rows, features)`` float64 matrix.
        labels: The target cells as text, one per row.
        groups: The group column's cells, or ``None`` without a group column.
    """

    source: str
    features: tuple[str, ...]
    target: str
    x: NDArray[np.float64]
    labels: tuple[str, ...]
    groups: tuple[str, ...] | None = None

    @property
    def rows(self) -> int:
        """Number of examples."""
        return int(self.x.shape[0])


def _number(text: str) -> float | None:
    """The cell as a float, NaN for a missing cell, None when it is not a number."""
    cell = text.strip()
    if cell in _MISSING:
        return math.nan
    try:
        return float(cell)
    except ValueError:
        return None


def class_order(labels: Sequence[str]) -> tuple[str, ...]:
    """Distinct labels in class-index order: numeric order when all are numbers, else text.

    Numeric order makes ``0, 1, 2, 10`` the classes 0..3 (scores keep their meaning as
    numbers for MSE and threshold agreement); text order is the stable fallback.
    """
    distinct = sorted(set(labels))
    values = [_number(label) for label in distinct]
    if all(v is not None and math.isfinite(v) for v in values):
        return tuple(sorted(distinct, key=lambda s: (float(s), s)))
    return tuple(distinct)


def _header(rows: list[list[str]], where: str) -> list[str]:
    if not rows:
        raise DtccError(where, "empty file: expected a header row naming the columns")
    header = [name.strip() for name in rows[0]]
    seen: set[str] = set()
    for i, name in enumerate(header):
        if not name:
            raise DtccError(f"{where}:1", f"column {i + 1} has no name")
        if name in seen:
            raise DtccError(f"{where}:1", f"column {name!r} appears twice")
        seen.add(name)
    return header


def _pick(header: list[str], target: str, features: Sequence[str], group_by: str,
          where: str) -> list[str]:
    """The feature columns: as given, else every column but the target and group."""
    for name, what in [(target, "target"), *((g, "group_by") for g in [group_by] if g),
                       *((f, "feature") for f in features)]:
        if name not in header:
            shown = ", ".join(header[:12]) + (", …" if len(header) > 12 else "")
            raise DtccError(f"{where}:1", f"no {what} column {name!r} (columns: {shown})")
    chosen = list(features) or [h for h in header if h not in (target, group_by)]
    for name in chosen:
        if name in (target, group_by):
            raise DtccError(f"{where}:1", f"column {name!r} cannot be a feature and the "
                            "target or group column")
    if not chosen:
        raise DtccError(f"{where}:1", "no feature columns left besides the target")
    if len(set(chosen)) != len(chosen):
        raise DtccError(f"{where}:1", "a feature column is listed twice")
    return chosen


def _read_rows(path: Path) -> list[list[str]]:
    where = str(path)
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            return [row for row in csv.reader(handle)]
    except OSError as exc:
        raise DtccError(where, f"cannot read data ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise DtccError(where, f"not UTF-8 text (byte {exc.start})") from None
    except csv.Error as exc:
        raise DtccError(where, f"not valid CSV ({exc})") from None


def read_csv(path: str | Path, target: str, features: Sequence[str] = (),
             group_by: str = "", problem: Problem = "classification") -> Table:
    """Load a CSV table.

    Args:
        path: The CSV file (header row first; blank lines are skipped).
        target: The target column.
        features: Feature columns in the order the tree numbers them; empty means every
            column except the target and the group column, in file order.
        group_by: A column whose equal values must stay in one fold ("" for none).
        problem: ``regression`` requires numeric targets.

    Raises:
        DtccError: ``file:line: what`` for a missing column, a ragged row, a feature cell
            that is missing or not a number, an empty target cell, or a table without rows.
    """
    file = Path(path)
    where = str(file)
    rows = _read_rows(file)
    header = _header(rows, where)
    chosen = _pick(header, target, features, group_by, where)
    index = {name: i for i, name in enumerate(header)}
    cols = [index[name] for name in chosen]
    matrix: list[list[float]] = []
    labels: list[str] = []
    groups: list[str] = []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise DtccError(f"{where}:{line}", f"has {len(row)} fields, the header has "
                            f"{len(header)}")
        matrix.append(_features(row, cols, chosen, f"{where}:{line}", len(matrix) + 1))
        labels.append(_label(row[index[target]], target, problem, f"{where}:{line}"))
        if group_by:
            groups.append(row[index[group_by]].strip())
    if not matrix:
        raise DtccError(where, "no data rows after the header")
    x = np.array(matrix, dtype=np.float64).reshape(len(matrix), len(chosen))
    return Table(where, tuple(chosen), target, x, tuple(labels),
                 tuple(groups) if group_by else None)


def _features(row: list[str], cols: list[int], names: list[str], where: str,
              number: int) -> list[float]:
    values = []
    for col, name in zip(cols, names, strict=True):
        value = _number(row[col])
        if value is None:
            raise DtccError(where, f"column {name!r}: {row[col].strip()!r} is not a number")
        if math.isnan(value):
            raise DtccError(where, f"row {number}, column {name!r}: missing value "
                            f"{row[col].strip()!r}; dtcc does not guess values (fill or "
                            "drop the row)")
        values.append(value)
    return values


def _label(cell: str, target: str, problem: Problem, where: str) -> str:
    label = cell.strip()
    if label in _MISSING:
        raise DtccError(where, f"target column {target!r} is empty")
    if problem == "regression":
        value = _number(label)
        if value is None or not math.isfinite(value):
            raise DtccError(where, f"target column {target!r}: {label!r} is not a number")
    return label
