"""The passes' property tests at 20× their examples: a bug hunt too long for every CI run.

CI runs the same properties at 1× (``-m "not slow"``); this one is ``slow`` and is run by
hand: ``python -m pytest -m slow tests/passes``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_float_contracts_hold_at_twenty_times_the_examples() -> None:
    env = {**os.environ, "DTCC_EXAMPLES_SCALE": "20"}
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-m", "not slow",
         "tests/passes/test_algebra.py", "tests/passes/test_deadcode.py",
         "tests/passes/test_merge.py"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=3600)
    assert done.returncode == 0, done.stdout[-4000:]
