"""Team runs through the run framework: resume ≡ uninterrupted, workers, log, adoption."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from dtcc.kinds.team.loop import evolve_team
from dtcc.run import RunDir
from tests.kinds.team.conftest import tiny


def _state(path: Path) -> dict:
    return json.loads((path / "checkpoint.json").read_text())["state"]


def test_resume_and_workers_give_the_same_run(tmp_path: Path) -> None:
    evolve_team(tiny(2), RunDir(tmp_path / "whole"))  # type: ignore[arg-type]
    evolve_team(tiny(1), RunDir(tmp_path / "resumed"))  # type: ignore[arg-type]
    evolve_team(tiny(2), RunDir(tmp_path / "resumed"), resume=True)  # type: ignore[arg-type]
    evolve_team(tiny(2, workers=2), RunDir(tmp_path / "two"))  # type: ignore[arg-type]
    whole = _state(tmp_path / "whole")
    assert whole == _state(tmp_path / "resumed") == _state(tmp_path / "two")
    rows = list(csv.DictReader((tmp_path / "whole" / "log.csv").open()))
    assert [int(r["generation"]) for r in rows] == [0, 1, 2]
    assert {"best", "mean", "kills_mean"} <= set(rows[0])
    assert len(whole["pops"]) == 12


def test_adoption_copies_one_genotype_into_every_population(tmp_path: Path) -> None:
    evolve_team(tiny(1), RunDir(tmp_path / "a"))  # type: ignore[arg-type]
    pops = [p["population"] for p in _state(tmp_path / "a")["pops"]]
    rows = [tuple(g) for pop in pops for g in pop]
    shared = {g for g in rows if sum(g in [tuple(x) for x in pop] for pop in pops) >= 6}
    assert shared  # the adopted genotype sits in most populations (the rest kept parents)


def test_single_tree_baseline_clones_the_tree(tmp_path: Path) -> None:
    outcome = evolve_team(tiny(1, mode="single"), RunDir(tmp_path / "s"))  # type: ignore[arg-type]
    state = _state(tmp_path / "s")
    assert len(state["pops"]) == 1
    bests = outcome.best
    assert bests is not None and all(b is not None for b in bests)
    assert len({b.phenotype for b in bests if b}) == 1
    assert len({json.dumps(b.leaves.q) for b in bests if b}) == 12  # each learns its own


def test_any_parallel_env_with_box_and_discrete_is_a_task(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DTCC_ALLOW_IMPORT", "magent2.environments.adversarial_pursuit_v4")
    import numpy as np

    from dtcc.kinds.team.evaluate import TeamEvaluator, TeamJob
    from dtcc.kinds.team.iql import IQLParams
    from dtcc.tasks.battlefield import get_task

    entry = "magent2.environments.adversarial_pursuit_v4:parallel_env"
    task = get_task(entry, 4)
    assert task.team[0] == "prey_0" and task.opponents[0] == "predator_0"
    assert task.features == "identity" and len(task.inputs) == task.n_raw
    assert task.n_actions != task.n_foe_actions  # each side draws from its own space
    evaluator = TeamEvaluator(entry, 4, IQLParams())
    result = evaluator(TeamJob(("if x[3] < 0.5 then leaf else leaf",) * len(task.team),
                               np.random.SeedSequence(0), 1))
    evaluator.close()
    assert len(result.fitness) == len(task.team) and result.agent_steps > 0


def test_the_run_directory_has_the_figure_and_team(team_file: Path) -> None:
    assert (team_file.parent / "fitness.png").stat().st_size > 1000
    assert (team_file.parent / "log.csv").exists()
