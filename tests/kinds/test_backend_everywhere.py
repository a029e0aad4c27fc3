"""A run's ``[fitness] backend`` runs all its episodes: search, final test and visits.

The final test and simplification's visit episodes used ``auto`` whatever the run said, so
a ``backend = "gymnasium"`` run still called the numba kernels at its end.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from dtcc.cli import main
from dtcc.rl.native import evaluator as native

CONTINUOUS = """
[coevo]
n_actions = 4
population = 6
selection = 2
n_pairs = 4
"""


def _toml(tmp_path: Path, backend: str, env: str = "CartPole-v1",
          grammar: str = "cartpole_orthogonal.bnf", extra: str = "") -> Path:
    path = tmp_path / f"{backend}.toml"
    path.write_text(f"""
[task]
env = "{env}"
[grammar]
path = "{grammar}"
[ge]
n_p = 4
genotype_length = 100
[fitness]
episodes = 2
backend = "{backend}"
[test]
episodes = 3
[run]
generations = 1
out = "{tmp_path / backend}"
{extra}""")
    return path


@pytest.fixture
def native_calls(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Every NativeEvaluator built (warm-up included) and every kernel call, by name."""
    calls: list[str] = []
    built = native.NativeEvaluator.__init__

    def init(self: Any, *args: Any, **kwargs: Any) -> None:
        calls.append("NativeEvaluator")
        built(self, *args, **kwargs)

    monkeypatch.setattr(native.NativeEvaluator, "__init__", init)
    for name in ("train_episodes", "greedy_episodes"):
        kernel = getattr(native, name)
        monkeypatch.setattr(native, name, lambda *a, _k=kernel, _n=name: (calls.append(_n),
                                                                          _k(*a))[1])
    return calls


@pytest.mark.e2e
def test_a_gymnasium_run_makes_no_native_call(tmp_path: Path, native_calls: list[str]
                                              ) -> None:
    assert main(["evolve", str(_toml(tmp_path, "gymnasium")), "--quiet"]) == 0
    assert (tmp_path / "gymnasium" / "simplified.policy.json").exists()
    assert native_calls == []


@pytest.mark.e2e
def test_a_continuous_gymnasium_run_makes_no_native_call(tmp_path: Path,
                                                         native_calls: list[str]) -> None:
    config = _toml(tmp_path, "gymnasium", "MountainCarContinuous-v0",
                   "mountaincar_continuous.bnf", CONTINUOUS)
    assert main(["evolve", str(config), "--quiet"]) == 0
    assert (tmp_path / "gymnasium" / "simplified.policy.json").exists()
    assert native_calls == []


@pytest.mark.e2e
def test_the_probe_sees_a_native_runs_calls(tmp_path: Path, native_calls: list[str]) -> None:
    assert main(["evolve", str(_toml(tmp_path, "native")), "--quiet"]) == 0
    assert "NativeEvaluator" in native_calls and "greedy_episodes" in native_calls
