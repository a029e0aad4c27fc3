"""``[fitness] episode_seeds`` and ``exploration_seeds``: the thesis code's shared seeding.

With both "fixed", every evaluation of a run trains on the same n_e starts with the same
Q-learning stream, so a tree's fitness is a function of the tree alone, on both backends
alike; "fresh" (the default) keeps every evaluation's own streams, as before.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.config import FitnessConfig, RunConfig, RunSettings, load
from dtcc.errors import ConfigError
from dtcc.ir import parse
from dtcc.kinds.episodic import evaluation_seed, fingerprint
from dtcc.rl import Evaluator, QParams
from dtcc.rl.episodes import SeedKey, SplitSeed, episode_seeds, generator
from dtcc.rl.native.evaluator import NativeEvaluator
from dtcc.tasks import get_task
from tests.runs import final_state

MC_TREE = "if x[1] < 0.0 then if x[0] > -0.9 then leaf else leaf else leaf"
THESIS = QParams(epsilon=0.05, learning_rate=0.001, discount=0.9, q_low=-1.0, q_high=1.0)


def _config(episodes: str = "fresh", exploration: str = "fresh", seed: int = 4) -> RunConfig:
    return RunConfig(fitness=FitnessConfig(episode_seeds=episodes,  # type: ignore[arg-type]
                                           exploration_seeds=exploration),  # type: ignore[arg-type]
                     run=RunSettings(seed=seed))


def test_the_defaults_give_every_evaluation_its_own_key_as_before() -> None:
    assert evaluation_seed(_config(), 3, 7) == SeedKey(4, (1, 3, 7))
    assert evaluation_seed(_config("fixed", "fixed"), 3, 7) == SeedKey(4, (5,))
    assert evaluation_seed(_config("fixed"), 3, 7) == SplitSeed(SeedKey(4, (5,)),
                                                                SeedKey(4, (1, 3, 7)))
    assert evaluation_seed(_config(exploration="fixed"), 3, 7) == SplitSeed(
        SeedKey(4, (1, 3, 7)), SeedKey(4, (5,)))


@pytest.mark.parametrize(("episodes", "exploration"), [("fixed", "fresh"), ("fresh", "fixed"),
                                                       ("fixed", "fixed")])
def test_a_fixed_stream_is_the_runs_alone(episodes: str, exploration: str) -> None:
    config = _config(episodes, exploration)
    a, b = evaluation_seed(config, 0, 0), evaluation_seed(config, 11, 37)
    starts = [episode_seeds(s, 10, "train") for s in (a, b)]
    draws = [generator(s, "q").random(5).tolist() for s in (a, b)]
    assert (starts[0] == starts[1]) == (episodes == "fixed")
    assert (draws[0] == draws[1]) == (exploration == "fixed")
    other = evaluation_seed(_config(episodes, exploration, seed=5), 0, 0)
    assert episode_seeds(other, 10, "train") != starts[0]  # from the run seed: runs differ


def test_fixed_fitness_is_a_function_of_the_tree_on_both_backends() -> None:
    task, tree = get_task("MountainCar-v0"), parse(MC_TREE)
    fixed, fresh = _config("fixed", "fixed"), _config()
    with Evaluator(task, THESIS, 6) as gym, NativeEvaluator(task, THESIS, 6) as native:
        for config, same in ((fixed, True), (fresh, False)):
            seeds = [evaluation_seed(config, g, i) for g, i in ((0, 0), (9, 3), (500, 199))]
            results = [gym.train(tree, s) for s in seeds]
            assert all(native.train(tree, s) == r for s, r in zip(seeds, results, strict=True))
            assert (len({(r.fitness, r.q) for r in results}) == 1) == same
        split = evaluation_seed(_config("fixed"), 2, 5)
        trained = gym.train(tree, split)
        assert native.train(tree, split) == trained
        actions = trained.leaf_actions()
        assert gym.evaluate(tree, actions, 5, split) == native.evaluate(tree, actions, 5, split)


def test_an_unknown_setting_is_refused() -> None:
    with pytest.raises(ConfigError, match="episode_seeds"):
        FitnessConfig(episode_seeds="shared")  # type: ignore[arg-type]


def test_the_defaults_leave_the_identity_of_older_runs_unchanged() -> None:
    config = RunConfig()
    assert "episode_seeds" not in fingerprint(config)
    assert "exploration_seeds" not in fingerprint(config)
    changed = replace(config, fitness=replace(config.fitness, episode_seeds="fixed"))
    assert 'episode_seeds = "fixed"' in fingerprint(changed)


def _toml(path: Path, backend: str) -> Path:
    path.write_text(f"""
[task]
env = "CartPole-v1"
[grammar]
path = "cartpole_orthogonal.bnf"
[ge]
n_p = 8
genotype_length = 100
[qlearning]
q_low = -1.0
q_high = 1.0
[fitness]
episodes = 3
backend = "{backend}"
episode_seeds = "fixed"
exploration_seeds = "fixed"
[test]
episodes = 2
[run]
seed = 3
generations = 3
out = "{path.with_suffix('')}"
""")
    return path


@pytest.mark.e2e
def test_a_fixed_run_is_the_same_on_both_backends_and_its_best_rescores(tmp_path: Path
                                                                         ) -> None:
    runs = {}
    for backend in ("gymnasium", "native"):
        config = _toml(tmp_path / f"{backend}.toml", backend)
        assert main(["evolve", str(config), "--quiet"]) == 0
        runs[backend] = config.with_suffix("")
    assert final_state(runs["gymnasium"]) == final_state(runs["native"])
    config = load(tmp_path / "native.toml")
    best = json.loads((runs["native"] / "checkpoint.json").read_text())["state"]["best"]
    with Evaluator(get_task("CartPole-v1"), config.qlearning, 3) as gym:
        again = gym.train(parse(best["phenotype"]), evaluation_seed(config, 0, 0))
    assert again.fitness == best["fitness"]
    assert [list(r) for r in again.q] == best["q"]
