"""CSV loading: every defect is one line naming file:line and the column."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dtcc.errors import DtccError
from dtcc.kinds.tabular.data import class_order, read_csv
from dtcc.tasks.tabular import input_names


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "t.csv"
    path.write_text(text, encoding="utf-8")
    return path


def test_reads_features_target_and_groups(tmp_path: Path) -> None:
    path = write(tmp_path, "a,b,patient,y\n1,2.5,p1,yes\n\n-3,0,p2,no\n4,-1e3,p1,yes\n")
    table = read_csv(path, "y", group_by="patient")
    assert table.features == ("a", "b")
    assert table.labels == ("yes", "no", "yes")
    assert table.groups == ("p1", "p2", "p1")
    assert table.x.tolist() == [[1.0, 2.5], [-3.0, 0.0], [4.0, -1e3]]


def test_features_in_the_given_order(tmp_path: Path) -> None:
    table = read_csv(write(tmp_path, "a,b,c,y\n1,2,3,0\n"), "y", features=["c", "a"])
    assert table.features == ("c", "a") and table.x.tolist() == [[3.0, 1.0]]


@pytest.mark.parametrize(("text", "kwargs", "message"), [
    ("", {}, r"t\.csv: empty file"),
    ("a,a,y\n1,2,0\n", {}, r"t\.csv:1: column 'a' appears twice"),
    ("a,b\n1,2\n", {}, r"t\.csv:1: no target column 'y' \(columns: a, b\)"),
    ("a,y\n1,0\n", {"features": ["zz"]}, r"t\.csv:1: no feature column 'zz'"),
    ("a,y\n1,0\n", {"group_by": "g"}, r"t\.csv:1: no group_by column 'g'"),
    ("a,y\n1,0\n2\n", {}, r"t\.csv:3: has 1 fields, the header has 2"),
    ("a,y\n1,0\nabc,1\n", {}, r"t\.csv:3: column 'a': 'abc' is not a number"),
    ("a,y\n1,0\n\n,1\n", {}, r"t\.csv:4: row 2, column 'a': missing value ''"),
    ("a,b,y\n1,nan,0\n", {}, r"t\.csv:2: row 1, column 'b': missing value 'nan'"),
    ("a,y\n1,0\n2,\n", {}, r"t\.csv:3: target column 'y' is empty"),
    ("a,y\n", {}, r"t\.csv: no data rows"),
    ("a,y\n1,high\n", {"problem": "regression"}, r"t\.csv:2: target column 'y': 'high' is "),
    ("y\n1\n", {}, r"t\.csv:1: no feature columns left"),
])
def test_errors_are_one_clear_line(tmp_path: Path, text: str, kwargs: dict[str, object],
                                   message: str) -> None:
    with pytest.raises(DtccError, match=message) as info:
        read_csv(write(tmp_path, text), "y", **kwargs)  # type: ignore[arg-type]
    assert "\n" not in str(info.value)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(DtccError, match="cannot read data"):
        read_csv(tmp_path / "nope.csv", "y")


def test_class_order_is_numeric_when_labels_are_numbers() -> None:
    assert class_order(["10", "2", "0", "2"]) == ("0", "2", "10")
    assert class_order(["b", "a", "10"]) == ("10", "a", "b")


def test_input_names_are_safe_distinct_identifiers() -> None:
    names = input_names(["mean radius", "mean-radius", "1st", "x", "int", "_a", "ok"])
    assert names == ("mean_radius", "mean_radius_2", "f_1st", "x_2", "int_2", "a", "ok")
    assert all(n.isidentifier() for n in names)


def test_sklearn_exports_load() -> None:
    data = Path(__file__).resolve().parents[3] / "examples" / "data"
    sizes = {"breast_cancer": (569, 30, 2), "wine": (178, 13, 3), "iris": (150, 4, 3)}
    for name, (rows, cols, classes) in sizes.items():
        table = read_csv(data / f"{name}.csv", "target")
        assert table.x.shape == (rows, cols) and len(class_order(table.labels)) == classes
        assert np.isfinite(table.x).all()
