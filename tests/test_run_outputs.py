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
    copy = tmp_path / "elsewhere" / "cartpole_orthogonal.bnf"
    copy.parent.mkdir()
    copy.write_text(shipped.read_text())
    # Issue 25, item 21: never an absolute path of the writer's machine.
    assert grammar_label(str(copy)) == "cartpole_orthogonal.bnf"


def test_provenance_names_other_grammars_relative_to_the_run(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from dtcc.kinds.outputs import grammar_label
    from dtcc.provenance import portable_command

    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "g.bnf").write_text("<s> ::= leaf\n")
    assert grammar_label(str(tmp_path / "mine" / "g.bnf")) == "mine/g.bnf"
    assert grammar_label("mine/g.bnf") == "mine/g.bnf"
    command = portable_command(["evolve", str(tmp_path / "c.toml"), "--out=/abs/run",
                                "--grammar", "/x y/g.bnf", "--seed", "2"])
    assert command == "dtcc evolve c.toml --out=run --grammar g.bnf --seed 2"


def _strings(value: object) -> list[str]:
    if isinstance(value, str):
        return [value]
    if isinstance(value, dict):
        return [s for v in value.values() for s in _strings(v)]
    if isinstance(value, list):
        return [s for v in value for s in _strings(v)]
    return []


def test_no_shipped_file_records_an_absolute_path() -> None:
    """Issue 25, item 21: the shipped policies name no path of the machine that wrote them."""
    import json
    import shlex

    root = Path(__file__).resolve().parent.parent
    files = sorted((root / "tests" / "data").glob("*.json"))
    assert files
    for path in files:
        provenance = json.loads(path.read_text())["provenance"]
        for text in _strings(provenance):
            for token in shlex.split(text):
                value = token.partition("=")[2] if token.startswith("--") else token
                assert not Path(value).is_absolute(), (path.name, text)
