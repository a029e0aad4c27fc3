"""The native backend gives the gymnasium backend's answers, number for number.

For every native task, orthogonal and oblique trees (with min-max features where the
thesis uses them), fixed and learned leaves and each Q-learning option, a training run on
both backends with the same seed must agree on the fitness, every return, the learned
Q-values, the visit counts and the steps; greedy tests on their returns and leaf visits.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from dtcc.errors import ConfigError, DtccError
from dtcc.ir import parse
from dtcc.ir.program import Features
from dtcc.rl import EarlyStopping, Evaluator, QParams, make_evaluator, resolve_backend
from dtcc.rl.native.evaluator import NativeEvaluator
from dtcc.tasks import get_task

ORTHO_CART = ("if x[3] < 0.414 then if x[3] < -0.626 then leaf else if x[2] < 0.152 then "
              "if x[2] > -0.008 then leaf else leaf else leaf else leaf")
OBLIQUE_CART = ("if lt(dot([0.3, -0.2, 0.9, 0.4]), 0.55) then if lt(dot([0.1, 0.5, -0.3, "
                "0.7]), 0.4) then leaf else leaf else leaf")
ORTHO_MC = "if x[1] < 0.0 then if x[0] > -0.9 then leaf else leaf else leaf"
OBLIQUE_MC = ("if lt(dot([0.4, -0.9]), -0.2) then if lt(dot([0.8, 0.3]), 0.7) then leaf "
              "else leaf else leaf")
ACRO = ("if x[4] / (x[5] + 0.5) < min(x[0], abs(x[1])) then leaf else if -x[5] >= 0.1 "
        "then action(2) else leaf")
CONTINUOUS = "if x[1] < 0.0 then leaf else if x[0] > -0.5 then slot(1) else leaf"
TABLE = ((-1.0,), (0.6,), (1.7,), (-0.2,))

THESIS = QParams(epsilon=0.05, learning_rate=0.001, discount=0.9)
CASES = [
    ("CartPole-v1", ORTHO_CART, None, THESIS, 6),
    ("CartPole-v1", OBLIQUE_CART, "minmax", THESIS, 6),
    ("MountainCar-v0", ORTHO_MC, None, THESIS, 4),
    ("MountainCar-v0", OBLIQUE_MC, "minmax", THESIS, 4),
    ("Acrobot-v1", ACRO, None, QParams(epsilon=0.3, learning_rate="auto", ties="first"), 2),
    ("CartPole-v1", ORTHO_CART, None,
     QParams(epsilon=1.0, epsilon_decay=0.99, decay_per="episode", learning_rate="auto",
             q_low=0.0, q_high=0.0, always_bootstrap=False, visit_offset=0), 8),
    ("MountainCar-v0", ORTHO_MC, None,
     QParams(epsilon=1.0, epsilon_decay=0.999, decay_per="step", learning_rate="auto"), 4),
]


def _pair(env: str, features: str | None, params: QParams, episodes: int,
          early: EarlyStopping | None = None) -> tuple[Evaluator, NativeEvaluator]:
    task, stage = get_task(env), Features(features) if features else None
    return (Evaluator(task, params, episodes, early, stage),
            NativeEvaluator(task, params, episodes, early, stage))


@pytest.mark.parametrize(("env", "text", "features", "params", "episodes"), CASES)
def test_training_and_test_agree(env: str, text: str, features: str | None,
                                 params: QParams, episodes: int) -> None:
    gym, native = _pair(env, features, params, episodes)
    tree = parse(text, get_task(env).signature)
    for seed in (0, np.random.SeedSequence(9).spawn(3)[2]):
        want, got = gym.train(tree, seed), native.train(tree, seed)
        assert got == want
        actions = want.leaf_actions()
        assert native.evaluate(tree, actions, 3, seed) == gym.evaluate(tree, actions, 3, seed)


def test_continuous_slots_and_early_stopping_agree() -> None:
    params = QParams(epsilon=1.0, epsilon_decay=0.99, decay_per="step", learning_rate="auto")
    tree = parse(CONTINUOUS)  # slots index the action table, not the task's actions
    stopped = []
    for early, seed in ((EarlyStopping(2, "all"), 4), (EarlyStopping(3, "window"), 5)):
        gym, native = _pair("MountainCarContinuous-v0", None, params, 12, early)
        want, got = gym.train(tree, seed, TABLE), native.train(tree, seed, TABLE)
        assert got == want
        stopped.append(got.stopped_early)
        actions = want.leaf_actions()
        assert native.evaluate(tree, actions, 2, seed, table=TABLE) == gym.evaluate(
            tree, actions, 2, seed, table=TABLE)
    assert any(stopped)  # the stopping rule itself was exercised


def test_noisy_tests_take_the_gymnasium_path() -> None:
    gym, native = _pair("CartPole-v1", None, THESIS, 1)
    tree = parse(ORTHO_CART, get_task("CartPole-v1").signature)
    actions = {i: i % 2 for i in range(5)}
    assert native.evaluate(tree, actions, 3, 1, 0.05) == gym.evaluate(tree, actions, 3, 1, 0.05)


def test_auto_chooses_native_only_where_there_is_a_kernel() -> None:
    assert resolve_backend("auto", get_task("CartPole-v1"), None) == "native"
    assert resolve_backend("auto", get_task("LunarLander-v3"), None) == "gymnasium"
    assert resolve_backend("gymnasium", get_task("CartPole-v1"), None) == "gymnasium"
    assert isinstance(make_evaluator(get_task("MountainCar-v0")), NativeEvaluator)
    with pytest.raises(ConfigError, match="no kernel for LunarLander-v3"):
        resolve_backend("native", get_task("LunarLander-v3"), None)
    with pytest.raises(ConfigError, match="must be one of"):
        resolve_backend("fast", get_task("CartPole-v1"), None)
    custom = replace(get_task("CartPole-v1"), max_episode_steps=100)
    assert resolve_backend("auto", custom, None) == "gymnasium"


def test_native_refuses_what_it_cannot_run() -> None:
    with pytest.raises(DtccError, match="no native implementation"):
        NativeEvaluator(get_task("LunarLander-v3"))
    native = NativeEvaluator(get_task("MountainCarContinuous-v0"))
    tree = parse(CONTINUOUS)
    with pytest.raises(DtccError, match="action table"):
        native.train(tree, 0)


def test_episode_loops_are_compiled_without_reference_counting() -> None:
    """The step loops must not count references: with NRT on they ran 3-5x slower.

    ``benchmarks/evaluation.py`` measures the speed; this pins the one flag behind it,
    and that the allocating entry points (which need NRT) keep it.
    """
    from dtcc.rl.native import kernel

    for loop in (kernel._train_loop, kernel._greedy_loop):
        assert loop.targetoptions.get("_nrt") is False, loop
    for entry in (kernel.train_episodes, kernel.greedy_episodes):
        assert entry.targetoptions.get("_nrt", True) is True, entry
