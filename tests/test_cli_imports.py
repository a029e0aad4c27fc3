"""``dtcc evolve`` of a classic-control config imports no other run kind's modules."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

_RUN = """
import sys
from dtcc.cli import main
code = main(["evolve", "--grammar", "cartpole_orthogonal.bnf", "--env", "CartPole-v1",
             "--generations", "0", "--population", "4", "--out", sys.argv[1], "--quiet"])
loaded = sorted({m for m in sys.modules for kind in ("vision", "tabular", "marl")
                 if m.startswith(f"dtcc.{kind}")} | {"matplotlib"} & set(sys.modules))
print(code, loaded)
"""


def test_a_cartpole_run_loads_neither_vision_tabular_team_nor_matplotlib(tmp_path: Path
                                                                          ) -> None:
    done = subprocess.run([sys.executable, "-c", _RUN, str(tmp_path / "run")],
                          capture_output=True, text=True, check=True, timeout=600)
    assert done.stdout.strip() == "0 []", done.stdout + done.stderr[-2000:]
    assert (tmp_path / "run" / "fitness.png").read_bytes()[:4] == b"\x89PNG"
