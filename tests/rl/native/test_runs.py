"""Whole runs: the backend changes the speed of a run, never its result."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dtcc.cli import main
from tests.runs import final_state

RUN = """
[task]
env = "{env}"
features = "{features}"
[grammar]
path = "{grammar}"
[ge]
n_p = 8
genotype_length = 100
[fitness]
episodes = 3
backend = "{backend}"
[test]
episodes = 3
[run]
seed = 3
generations = {generations}
out = "{out}"
"""


def _config(tmp_path: Path, name: str, backend: str, generations: int = 2,
            env: str = "MountainCar-v0", grammar: str = "mountaincar_oblique.bnf",
            features: str = "minmax") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(RUN.format(env=env, grammar=grammar, features=features, backend=backend,
                               generations=generations, out=tmp_path / name))
    return path


def _policy(run: Path) -> dict[str, object]:
    policy = json.loads((run / "best.policy.json").read_text())
    return {"tree": policy["tree"], "metrics": policy["metrics"], "leaves": policy["leaves"]}


@pytest.mark.e2e
@pytest.mark.parametrize(("env", "grammar", "features"), [
    ("MountainCar-v0", "mountaincar_oblique.bnf", "minmax"),
    ("CartPole-v1", "cartpole_orthogonal.bnf", "identity"),
])
def test_native_and_gymnasium_runs_are_identical(tmp_path: Path, env: str, grammar: str,
                                                 features: str) -> None:
    for backend in ("native", "gymnasium"):
        config = _config(tmp_path, backend, backend, env=env, grammar=grammar,
                         features=features)
        assert main(["evolve", str(config), "--quiet"]) == 0
    assert final_state(tmp_path / "native") == final_state(tmp_path / "gymnasium")
    assert _policy(tmp_path / "native") == _policy(tmp_path / "gymnasium")


@pytest.mark.e2e
def test_a_native_run_resumes_on_gymnasium_as_if_uninterrupted(tmp_path: Path) -> None:
    assert main(["evolve", str(_config(tmp_path, "whole", "native", 3)), "--quiet"]) == 0
    assert main(["evolve", str(_config(tmp_path, "part", "native", 1)), "--quiet"]) == 0
    assert main(["evolve", str(_config(tmp_path, "part", "gymnasium", 3)), "--resume",
                 "--quiet"]) == 0
    assert final_state(tmp_path / "whole") == final_state(tmp_path / "part")


@pytest.mark.e2e
def test_native_without_a_kernel_is_one_clear_error(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    config = _config(tmp_path, "lander", "native", env="LunarLander-v3",
                     grammar="lunarlander_oblique.bnf", features="identity")
    assert main(["evolve", str(config), "--quiet"]) != 0
    err = capsys.readouterr().err
    assert "fitness.backend" in err and "no kernel for LunarLander-v3" in err
