"""Figures are PNG files drawn without pyplot (``dtcc.plots``)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

_DRAW = """
import sys
from dtcc.plots import actions_plot, fitness_plot
out = sys.argv[1]
fitness_plot(out + "/fitness.png", [0, 1, 2], [1.0, 2.0, 3.0], [0.5, 1.0, 2.5], "t", 2.0)
actions_plot(out + "/actions.png", [[[0.1, 0.2]], [[0.3, 0.1]]], [[[0.0, 0.1]], [[0.1, 0.0]]],
             ["force", "gain"], "t", [(-1.0, 1.0), (0.0, 1.0)], ["N", ""])
print("pyplot" if "matplotlib.pyplot" in sys.modules else "no pyplot")
"""


def test_figures_are_png_and_pyplot_is_never_imported(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, "-c", _DRAW, str(tmp_path)], capture_output=True,
                          text=True, check=True, timeout=300)
    assert done.stdout.strip() == "no pyplot"
    for name in ("fitness.png", "actions.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, name
