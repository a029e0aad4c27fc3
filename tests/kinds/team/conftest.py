"""Shared fixtures: real magent2 observations, and one tiny evolved team."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dtcc.kinds.team.config import from_dict
from dtcc.kinds.team.finish import finish_team
from dtcc.kinds.team.loop import evolve_team
from dtcc.run import RunDir
from dtcc.tasks.battlefield import get_task

pytest.importorskip("magent2")


def tiny(gens: int = 2, workers: int = 1, mode: str = "coevolution", seed: int = 3) -> object:
    return from_dict({"task": {"kind": "team", "max_cycles": 12},
                      "ge": {"n_p": 4, "genotype_length": 60},
                      "team": {"episodes": 2, "mode": mode},
                      "test": {"episodes": 2, "max_cycles": 12},
                      "run": {"seed": seed, "generations": gens, "workers": workers}})


@pytest.fixture(scope="session")
def recorded() -> list[tuple[np.ndarray, int, int]]:
    """(observation, live allies, live enemies) of blue agents over 60 random steps."""
    task = get_task("battlefield", 60)
    env = task.make_env()
    obs, _ = env.reset(seed=11)
    rng = np.random.default_rng(5)
    out = []
    for step in range(60):
        blues = [a for a in env.agents if a.startswith("blue")]
        reds = [a for a in env.agents if a.startswith("red")]
        if step % 6 == 0:
            out += [(obs[a].copy(), len(blues), len(reds)) for a in blues]
        obs, *_ = env.step({a: int(rng.integers(21)) for a in env.agents})
    env.close()
    return out


@pytest.fixture(scope="session")
def team_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A best.team.json from a two-generation co-evolution (12-step episodes)."""
    out = tmp_path_factory.mktemp("team") / "run"
    config = tiny()
    outcome = evolve_team(config, RunDir(out))  # type: ignore[arg-type]
    finish_team(config, outcome.run_dir, outcome.best or [], outcome.rows, "test")  # type: ignore[arg-type]
    return out / "best.team.json"
