"""What a pipeline user meets when an option does not fit (issue 25, item 19).

``simplify`` on a pipeline says what it can do (the run already wrote
``simplified.policy.json``), and a bad ``--max-steps`` is named as itself, never as
``--baseline``, with or without a baseline. One line each, exit status 2.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from dtcc.cli import main
from tests.kinds.vision.test_review import pipeline  # noqa: F401  (the module's fixture)


def _line(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    assert main(list(args)) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith("dtcc: error: "), err
    return err


def test_simplify_says_the_run_simplified_the_pipeline(
        pipeline: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:  # noqa: F811
    out = tmp_path / "s.policy.json"
    line = _line(capsys, "simplify", str(pipeline), "-o", str(out))
    assert "simplified.policy.json" in line and "vision pipeline" in line
    assert not out.exists()


@pytest.mark.parametrize("baseline", [[], ["--baseline", "random"]])
def test_a_bad_max_steps_is_named_as_itself(
        pipeline: Path, baseline: list[str],  # noqa: F811
        capsys: pytest.CaptureFixture[str]) -> None:
    line = _line(capsys, "test", str(pipeline), "--max-steps", "0", *baseline)
    assert line.startswith("dtcc: error: --max-steps: ") and "--baseline" not in line
