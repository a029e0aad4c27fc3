"""A finished ``dtcc evolve`` leaves the simplified policy and its compiled code behind."""

import ast
import json
import subprocess
from pathlib import Path

import pytest

from dtcc.cli import main

CONFIG = """
[task]
env = "CartPole-v1"
[grammar]
path = "cartpole_orthogonal.bnf"
[ge]
n_p = 6
genotype_length = 150
[fitness]
episodes = 2
[test]
episodes = 3
[run]
seed = 1
generations = 1
out = "{out}"
"""


@pytest.mark.e2e
@pytest.mark.c_lang
def test_evolve_writes_simplified_policy_and_code(tmp_path: Path) -> None:
    config = tmp_path / "c.toml"
    config.write_text(CONFIG.format(out=tmp_path / "run"))
    assert main(["evolve", str(config), "--quiet"]) == 0
    run = tmp_path / "run"
    simplified = json.loads((run / "simplified.policy.json").read_text())
    best = json.loads((run / "best.policy.json").read_text())
    assert simplified["metrics"]["splits"] <= best["metrics"]["splits"]
    assert simplified["metrics"]["complexity_M"] <= best["metrics"]["complexity_M"]
    assert "visits(3 episodes, seed 1)" in simplified["provenance"]["passes"]
    assert best["provenance"]["grammar"] == "cartpole_orthogonal.bnf"  # shipped: by name
    ast.parse((run / "policy.py").read_text())
    assert "# Rule sheet: CartPole-v1" in (run / "policy.md").read_text()
    build = subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic",
                            "-c", "policy.c", "-o", "policy.o"], cwd=run, capture_output=True,
                           text=True)
    assert build.returncode == 0, build.stderr


def test_provenance_names_a_shipped_grammar_by_file_name(tmp_path: Path) -> None:
    from dtcc.kinds.outputs import grammar_label
    from dtcc.resources import grammar_path

    shipped = grammar_path("cartpole_orthogonal.bnf")
    assert grammar_label(str(shipped)) == "cartpole_orthogonal.bnf"
    copy = tmp_path / "cartpole_orthogonal.bnf"
    copy.write_text(shipped.read_text())
    assert grammar_label(str(copy)) == str(copy)
