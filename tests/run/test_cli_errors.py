"""Bad input to ``dtcc evolve``/``dtcc test``: one clear line, exit status 2, nothing clobbered."""

import subprocess
import sys
from pathlib import Path

import pytest

GOOD = """
[task]
env = "{env}"
[grammar]
path = "{grammar}"
[ge]
n_p = 4
genotype_length = 100
[fitness]
episodes = 1
[test]
episodes = 1
[run]
generations = 1
out = "{out}"
"""


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "dtcc.cli", *args], capture_output=True,
                          text=True, timeout=120)


def _config(tmp_path: Path, env: str = "CartPole-v1", grammar: str = "cartpole_orthogonal.bnf",
            out: str | None = None, extra: str = "") -> Path:
    path = tmp_path / "c.toml"
    path.write_text(GOOD.format(env=env, grammar=grammar, out=out or tmp_path / "run") + extra)
    return path


def _one_error_line(result: subprocess.CompletedProcess[str], *fragments: str) -> None:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("dtcc: error: "), lines[0]
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


@pytest.mark.e2e
def test_unknown_env_id(tmp_path: Path) -> None:
    result = _run("evolve", str(_config(tmp_path, env="CartPole-v9")))
    _one_error_line(result, "CartPole-v9", "CartPole-v1")
    assert not (tmp_path / "run").exists()


@pytest.mark.e2e
def test_grammar_names_an_input_the_task_lacks(tmp_path: Path) -> None:
    grammar = tmp_path / "wide.bnf"
    grammar.write_text("<dt> ::= if x[7] < <c> then leaf else leaf\n<c> ::= 0 | 1\n")
    result = _run("evolve", str(_config(tmp_path, grammar=str(grammar))))
    _one_error_line(result, "x[7]", "4 inputs")


@pytest.mark.e2e
def test_config_unknown_key_and_wrong_type(tmp_path: Path) -> None:
    _one_error_line(_run("evolve", str(_config(tmp_path, extra="[qlearning]\ngama = 0.9\n"))),
                    "qlearning.gama", "unknown key")
    bad = _config(tmp_path).read_text().replace("n_p = 4", 'n_p = "four"')
    (tmp_path / "c.toml").write_text(bad)
    _one_error_line(_run("evolve", str(tmp_path / "c.toml")), "ge.n_p", "expected an integer")


@pytest.mark.e2e
def test_unwritable_output_directory(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    result = _run("evolve", str(_config(tmp_path, out=str(blocker / "run"))))
    _one_error_line(result, "not writable")
    assert blocker.read_text() == "not a directory"


@pytest.mark.e2e
def test_corrupted_checkpoint_is_refused_and_kept(tmp_path: Path) -> None:
    config = _config(tmp_path)
    assert _run("evolve", str(config), "--quiet").returncode == 0
    checkpoint = tmp_path / "run" / "checkpoint.json"
    checkpoint.write_text('{"format": "dtcc.checkpoint/1", "config": ')
    # The lock marker .dtcc-run records who holds the run: it may change; nothing else may.
    before = {p.name: p.read_bytes() for p in (tmp_path / "run").iterdir()
              if p.name != ".dtcc-run"}
    _one_error_line(_run("evolve", str(config), "--resume"), "corrupted checkpoint")
    assert {p.name: p.read_bytes() for p in (tmp_path / "run").iterdir()
            if p.name != ".dtcc-run"} == before


@pytest.mark.e2e
def test_existing_run_is_not_overwritten(tmp_path: Path) -> None:
    config = _config(tmp_path)
    assert _run("evolve", str(config), "--quiet").returncode == 0
    before = (tmp_path / "run" / "checkpoint.json").read_bytes()
    _one_error_line(_run("evolve", str(config)), "already holds a run", "--resume")
    assert (tmp_path / "run" / "checkpoint.json").read_bytes() == before
    _one_error_line(_run("evolve", str(config), "--resume", "--seed", "5"),
                    "different configuration")


@pytest.mark.e2e
def test_test_command_json_and_errors(tmp_path: Path) -> None:
    import json

    config = _config(tmp_path)
    assert _run("evolve", str(config), "--quiet").returncode == 0
    result = _run("test", str(tmp_path / "run" / "best.policy.json"), "--episodes", "3",
                  "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["episodes"] == 3
    assert {"mean", "std", "min", "max", "solved_share"} <= set(summary)
    assert summary["min"] <= summary["mean"] <= summary["max"]
    _one_error_line(_run("test", str(tmp_path / "missing.policy.json")), "cannot read")
