"""A table ``dtcc test --data`` cannot score honestly is refused (issue 25, item 10).

A missing feature cell (empty, ``nan``, ``NA``) is one line naming its line, row and column,
when training and when testing; a table whose labels are not the policy's classes (say,
relabelled 0/1/2) is one line naming the labels, never a score.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from dtcc.cli import main
from tests.policy.helpers import IRIS, iris_policy


def _table(tmp_path: Path, edit: dict[int, tuple[int, str]] | None = None,
           labels: dict[str, str] | None = None) -> Path:
    """iris.csv with cells replaced (line -> (column, text)) and labels renamed."""
    lines = IRIS.read_text(encoding="utf-8").splitlines()
    for number, (column, text) in (edit or {}).items():
        cells = lines[number - 1].split(",")
        cells[column] = text
        lines[number - 1] = ",".join(cells)
    for old, new in (labels or {}).items():
        lines = [line[: -len(old)] + new if line.endswith("," + old) else line
                 for line in lines]
    path = tmp_path / "table.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _one_line(capsys: pytest.CaptureFixture[str]) -> str:
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("dtcc: error: ") and captured.err.count("\n") == 1
    return captured.err


@pytest.mark.parametrize("cell", ["", "nan", "NaN", " NA "])
def test_a_missing_cell_is_refused_with_its_row_and_column(
        tmp_path: Path, cell: str, capsys: pytest.CaptureFixture[str]) -> None:
    policy = iris_policy().save(tmp_path / "iris.policy.json")
    data = _table(tmp_path, {7: (1, cell)})
    assert main(["test", str(policy), "--data", str(data), "--json"]) == 2
    err = _one_line(capsys)
    assert "table.csv:7" in err and "row 6" in err and "'sepal width (cm)'" in err
    assert "missing" in err


def test_relabelled_classes_are_refused(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    policy = iris_policy().save(tmp_path / "iris.policy.json")
    data = _table(tmp_path, labels={"setosa": "0", "versicolor": "1", "virginica": "2"})
    assert main(["test", str(policy), "--data", str(data), "--json"]) == 2
    err = _one_line(capsys)
    assert "'0', '1', '2'" in err and "setosa, versicolor, virginica" in err
    partly = _table(tmp_path, labels={"virginica": "Virginica"})
    assert main(["test", str(policy), "--data", str(partly)]) == 2
    err = _one_line(capsys)
    assert "'Virginica'" in err and "50 rows" in err


def test_a_table_of_the_policys_classes_scores(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    policy = iris_policy().save(tmp_path / "iris.policy.json")
    only_two = "\n".join(line for line in IRIS.read_text().splitlines()
                         if not line.endswith(",setosa")) + "\n"
    data = tmp_path / "two.csv"
    data.write_text(only_two)  # a class the table lacks is fine: it is a subset
    assert main(["test", str(policy), "--data", str(data), "--json"]) == 0
    assert '"rows": 100' in capsys.readouterr().out


def test_training_on_a_table_with_a_missing_cell_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    data = _table(tmp_path, {12: (3, "nan")})
    config = tmp_path / "iris.toml"
    config.write_text(f'[task]\nkind = "tabular"\ndata = "{data}"\ntarget = "target"\n'
                      '[search]\nn_p = 10\n[run]\ngenerations = 1\n')
    assert main(["evolve", str(config), "--out", str(tmp_path / "run"), "--quiet"]) == 2
    err = _one_line(capsys)
    assert "table.csv:12" in err and "'petal width (cm)'" in err
    assert not (tmp_path / "run" / "best.policy.json").exists()
