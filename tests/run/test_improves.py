"""Each run kind learns: at a tiny budget on a real task, generation N beats generation 0.

The runs are seeded, so each assertion is deterministic; it fails if a change breaks the
search, the evaluator or the replacement of a kind (e.g. fitness told to the wrong slots).
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dtcc.config import from_dict
from dtcc.kinds.registry import evolve
from dtcc.kinds.tabular import evolve_tabular
from dtcc.run import RunDir

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _gym(env: str, grammar: str, out: Path, extra: dict[str, Any]) -> dict[str, Any]:
    data: dict[str, Any] = {
        "task": {"env": env}, "grammar": {"path": grammar},
        "ge": {"n_p": 20, "genotype_length": 100, "p_c": 0.1},
        "fitness": {"episodes": 3}, "test": {"episodes": 2},
        "run": {"seed": 1, "generations": 6, "out": str(out)}}
    for key, table in extra.items():
        data.setdefault(key, {}).update(table)
    return data


def _improved(rows: list[dict[str, Any]], column: str) -> tuple[float, float]:
    return float(rows[0][column]), float(rows[-1][column])


@pytest.mark.e2e
def test_discrete_run_improves_on_cartpole(tmp_path: Path) -> None:
    config = from_dict(_gym("CartPole-v1", "cartpole_orthogonal.bnf", tmp_path / "d", {}))
    outcome = evolve(config, RunDir(config.run.out))
    first, last = _improved(outcome.rows, "mean")
    assert last > first + 10, (first, last)
    assert outcome.rows[-1]["best"] >= outcome.rows[0]["best"]


@pytest.mark.e2e
def test_coevolution_run_improves_on_mountaincar_continuous(tmp_path: Path) -> None:
    extra = {"coevo": {"n_actions": 4, "population": 10, "selection": 3, "n_pairs": 20},
             "qlearning": {"epsilon": 0.05, "learning_rate": 0.001}}
    config = from_dict(_gym("MountainCarContinuous-v0", "mountaincar_continuous.bnf",
                            tmp_path / "c", extra))
    outcome = evolve(config, RunDir(config.run.out))
    first, last = _improved(outcome.rows, "mean")
    assert last > first + 20, (first, last)


@pytest.mark.e2e
def test_tabular_run_improves_on_breast_cancer(tmp_path: Path) -> None:
    data = tomllib.loads((EXAMPLES / "tabular_breast_cancer.toml").read_text())
    data["task"]["data"] = str(EXAMPLES / data["task"]["data"])
    data["search"].update(n_p=20)
    data["run"].update(generations=6)
    outcome = evolve_tabular(data, tmp_path / "t")
    first, last = _improved(outcome.log, "mean_accuracy")
    assert last > first + 0.02, (first, last)


def test_the_early_stopping_score_reaches_the_worker() -> None:
    from dataclasses import replace

    from dtcc.ir import parse
    from dtcc.kinds.episodic import FitnessWorker, Job
    from dtcc.tasks import get_task

    base = from_dict(_gym("CartPole-v1", "cartpole_orthogonal.bnf", Path("unused"),
                          {"fitness": {"episodes": 40, "early_stopping": 5}}))
    tree = "if x[2] < 0 then leaf else leaf"
    parse(tree, get_task("CartPole-v1").signature)
    seed = np.random.SeedSequence(3)
    fitness = {}
    for score in ("all", "window"):
        config = replace(base, fitness=replace(base.fitness, early_stopping_score=score))
        worker = FitnessWorker(config)
        fitness[score] = worker(Job(tree, seed)).fitness
        worker.close()
    assert fitness["all"] != fitness["window"], fitness
