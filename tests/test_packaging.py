"""Every subpackage of dtcc ships in the wheel (a missing one breaks only installed copies)."""

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_subpackage_is_listed_in_pyproject() -> None:
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
                 ["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "dtcc").rglob(
        "__init__.py")}
    assert found <= listed, sorted(found - listed)
