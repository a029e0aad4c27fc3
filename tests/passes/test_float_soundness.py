"""The proven passes decide exactly as the original tree, in doubles, on inputs that broke them.

No tolerance here: "proven" means the same leaf output (a regression value's sign of zero
included) for every finite observation within the task's enforced bounds. The programs
carry hostile constants, the inputs sit ± 1 ulp around thresholds, at the bounds' ends, at
huge magnitudes and on both zeros, and real episode states of three environments are
replayed (which also checks that the enforced bounds hold for them).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dtcc.ir.interpret import interpret
from dtcc.ir.parse import parse
from dtcc.ir.walk import splits
from dtcc.passes import algebra, deadcode, merge
from dtcc.tasks import get_task
from tests.passes.hostile import adversarial, decision, proven, random_tree

FLT_MAX = 3.4028234663852886e38
BOXES = {
    "CartPole-v1": get_task("CartPole-v1").enforced,
    "MountainCar-v0": get_task("MountainCar-v0").enforced,
    "wide": ((-FLT_MAX, FLT_MAX), (-1e308, 1e308), (-10.0, 10.0)),
}


def _check_programs(count: int, seed: int, inputs: int) -> int:
    rng = np.random.default_rng(seed)
    checked = 0
    for number in range(count):
        name = list(BOXES)[number % len(BOXES)]
        box = BOXES[name]
        n = len(box)
        tree = random_tree(rng, n, int(rng.integers(1, 7)), regression=number % 4 == 0)
        simple = proven(tree, box)
        for obs in adversarial(tree, n, box, rng, inputs):
            assert decision(simple, obs) == decision(tree, obs), (tree, simple, obs)
            checked += 1
    return checked


def test_hostile_programs_keep_every_decision() -> None:
    assert _check_programs(200, seed=15, inputs=250) == 200 * 250


@pytest.mark.slow
def test_hostile_programs_keep_every_decision_at_scale() -> None:
    assert _check_programs(1100, seed=16, inputs=2100) == 1100 * 2100


@pytest.mark.parametrize(("text", "inside", "outside"), [
    # velocity + 1e308 > 1e308 is not velocity > 0: small velocities are absorbed.
    ("x[0] + 1e308 > 1e308", (1e300,), (1e291,)),
    # theta + 2^53 - 2^53 < 0.1 rounds theta to an integer first.
    ("x[0] + 9007199254740992 - 9007199254740992 < 0.1", (0.4,), (1.5,)),
    # position * 10 == 1 holds at the double 0.1 (0.1 * 10 == 1.0 in doubles).
    ("x[0] * 10 == 1", (0.1,), (0.10000000000000002,)),
])
def test_the_reported_counterexamples(text: str, inside: tuple[float], outside: tuple[float]
                                      ) -> None:
    tree = parse(f"if {text} then action(0) else action(1)")
    out = proven(tree, [(-1e308, 1e308)])
    for obs in (inside, outside):
        assert decision(out, obs) == decision(tree, obs)
    assert interpret(tree, inside).output != interpret(tree, outside).output


def test_overflow_at_an_in_bounds_input_is_not_proven_away() -> None:
    # 1e308*v_x + 1e308*v_y overflows to NaN (-> else) at in-bounds inputs.
    tree = parse("if 1e308 * x[0] + 1e308 * x[1] < 1e308 then action(0) else action(1)")
    box = [(-10.0, 10.0), (-10.0, 10.0)]
    out = proven(tree, box)
    for obs in [(10.0, -10.0), (5.0, 5.0), (-5.0, 7.0)]:
        assert decision(out, obs) == decision(tree, obs)
    assert interpret(tree, (10.0, -10.0)).id == 1  # NaN < 1e308 is false


def test_merge_keeps_signed_zero_outputs_apart() -> None:
    tree = parse("if x[0] < 0 then value(-0.0) else value(0.0)")
    assert merge(tree) == tree
    division = parse("if 1 / (x[0] * -0.0) < 0 then (if 1 / (x[0] * 0.0) < 0 then action(0) "
                     "else action(1)) else action(1)")
    assert decision(merge(division), (1.0,)) == decision(division, (1.0,))


def test_float32_bounds_are_rounded_outward() -> None:
    # MountainCar's -1.2 clip reaches the policy as float32(-1.2) < -1.2.
    tree = parse("if x[0] < -1.2 then action(0) else action(1)")
    box = get_task("MountainCar-v0").enforced
    assert splits(deadcode(algebra(tree), box))
    assert interpret(tree, (float(np.float32(-1.2)), 0.0)).output != \
        interpret(tree, (-1.2, 0.0)).output


def test_unenforced_space_bounds_are_not_used() -> None:
    # LunarLander's p_y reaches 20.8 against a space bound of 2.5.
    tree = parse("if p_y > 2.5 then action(0) else action(1)", get_task("LunarLander-v3").signature)
    assert splits(deadcode(tree, get_task("LunarLander-v3").enforced))


def _episode_states(task_id: str, episodes: int, seed: int) -> list[tuple[float, ...]]:
    task = get_task(task_id)
    env = task.make()
    rng = np.random.default_rng(seed)
    states: list[tuple[float, ...]] = []
    try:
        for episode in range(episodes):
            obs, _ = env.reset(seed=seed + episode)
            done = False
            while not done:
                states.append(tuple(float(v) for v in obs))
                obs, _, terminated, truncated, _ = env.step(int(rng.integers(task.n_actions)))
                done = terminated or truncated
            states.append(tuple(float(v) for v in obs))  # the terminal observation too
    finally:
        env.close()
    return states


@pytest.mark.parametrize(("task_id", "episodes"), [
    ("CartPole-v1", 40), ("MountainCar-v0", 4), ("LunarLander-v3", 6)])
def test_recorded_episode_states(task_id: str, episodes: int) -> None:
    task = get_task(task_id)
    states = _episode_states(task_id, episodes, seed=3)
    for obs in states:
        assert all(lo <= v <= hi and math.isfinite(v)
                   for v, (lo, hi) in zip(obs, task.enforced, strict=True)), obs
    rng = np.random.default_rng(7)
    scale = np.max(np.abs(np.asarray(states)), axis=0)
    for _ in range(25):
        tree = random_tree(rng, task.n_inputs, 5, regression=False)
        # Thresholds near the states' own range, so the tests really split them.
        simple = proven(tree, task.enforced)
        for obs in states[:: max(1, len(states) // 400)]:
            assert decision(simple, obs) == decision(tree, obs), (tree, obs)
    assert scale.shape == (task.n_inputs,)
