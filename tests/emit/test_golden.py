"""Golden files (STYLE rule 7): the emitted text of each hand-built policy, exactly.

Regenerate with ``pytest tests/emit --update-golden`` after an intended change, and review
the diff like code.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from dtcc.emit import render
from tests.emit import policies

GOLDEN = Path(__file__).resolve().parent.parent / "golden"
CASES = [(name, target) for name in sorted(policies.ALL) for target in ("python", "c", "markdown")]


@pytest.mark.parametrize(("name", "target"), CASES)
def test_golden(name: str, target: str, update_golden: bool) -> None:
    files = render(policies.ALL[name](), target)
    folder = GOLDEN / name
    for file_name, text in files.items():
        path = folder / file_name
        if update_golden:
            folder.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
            continue
        assert path.is_file(), f"missing golden file {path}; run pytest --update-golden"
        assert text == path.read_text(encoding="utf-8"), f"{path} differs from the output"


def test_golden_folder_has_no_strays() -> None:
    expected = {f"{name}/{file_name}" for name, target in CASES
                for file_name in render(policies.ALL[name](), target)}
    found = {str(p.relative_to(GOLDEN)) for p in GOLDEN.rglob("*") if p.is_file()}
    assert found == expected
