"""Write the tables that ship inside scikit-learn as CSV files next to this script.

dtcc's tabular examples must run from a clean checkout without downloading anything, so the
CSVs are committed; this script is how they were made (``python examples/data/export_sklearn.py``
with scikit-learn installed, e.g. ``pip install scikit-learn``). Numbers are written with
``repr`` so they read back as the same doubles; class labels are the datasets' own names.
"""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent


def _export(name: str, loader: Callable[[], Any], labels: list[str] | None = None) -> Path:
    bunch = loader()
    names = labels or [str(n) for n in bunch.target_names]
    path = HERE / f"{name}.csv"
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow([*bunch.feature_names, "target"])
        for row, target in zip(bunch.data.tolist(), bunch.target.tolist(), strict=True):
            writer.writerow([*(repr(float(v)) for v in row), names[int(target)]])
    return path


def main() -> None:
    """Export breast cancer, wine and iris."""
    from sklearn import datasets

    for name, loader in (("breast_cancer", datasets.load_breast_cancer),
                         ("wine", datasets.load_wine), ("iris", datasets.load_iris)):
        print(_export(name, loader))


if __name__ == "__main__":
    main()
