from __future__ import annotations

import math

import gymnasium
import pytest

from dtcc.errors import ConfigError, DtccError
from dtcc.ir.program import Features
from dtcc.tasks import BUILTIN_TASKS, feature_stage, get_task, minmax_bounds, program_inputs


@pytest.mark.parametrize("task_id", sorted(BUILTIN_TASKS))
def test_builtin_specs_match_the_real_spaces(task_id: str) -> None:
    task = get_task(task_id)
    env = task.make()
    try:
        obs_space, act_space = env.observation_space, env.action_space
        assert isinstance(obs_space, gymnasium.spaces.Box)
        assert obs_space.shape == (task.n_inputs,)
        if task.output_kind == "discrete":
            assert isinstance(act_space, gymnasium.spaces.Discrete)
            assert act_space.n == task.n_actions
        else:
            assert act_space.shape == (task.n_actions,)
            # UMDA_c clips action sets to exactly the space's own bounds.
            assert task.action_bounds == tuple(zip(act_space.low.tolist(),
                                                   act_space.high.tolist(), strict=True))
            assert len(task.action_units) == task.n_actions
        for spec, low, high in zip(task.inputs, obs_space.low, obs_space.high, strict=True):
            # Bounds are sound: never tighter than the space (infinite where unbounded).
            assert spec.low <= low + 1e-6 and spec.high >= high - 1e-6
            assert spec.name.isidentifier() and spec.label
        assert env.spec is not None and env.spec.max_episode_steps == task.max_episode_steps
    finally:
        env.close()
    assert task.signature.input_names == tuple(i.name for i in task.inputs)
    assert task.signature.n_outputs == task.n_actions


def test_thesis_numbers() -> None:
    cart = get_task("CartPole-v1")
    assert [i.name for i in cart.inputs] == ["x", "v", "theta", "omega"]
    assert cart.actions == ("push_left", "push_right") and cart.solve_threshold == 475
    assert math.isinf(cart.inputs[1].high) and cart.scales[1] == (-5.0, 5.0)
    assert get_task("MountainCar-v0").solve_threshold == -110
    lander = get_task("LunarLander-v3")
    assert lander.actions == ("nop", "left", "main", "right") and lander.n_inputs == 8
    cont = get_task("LunarLander-v3", continuous=True)
    assert cont.output_kind == "continuous" and cont.n_actions == 2
    assert cont.make().action_space.shape == (2,)
    assert get_task("MountainCarContinuous-v0").solve_threshold == 90
    by_id = get_task("LunarLanderContinuous-v3")
    assert (by_id.inputs, by_id.actions, by_id.action_bounds) == (
        cont.inputs, cont.actions, cont.action_bounds)
    assert by_id.output_kind == "continuous" and by_id.solve_threshold == 200


def test_continuous_tasks_need_finite_action_bounds() -> None:
    from dtcc.ir.program import InputSpec
    from dtcc.tasks import TaskSpec

    with pytest.raises(DtccError, match="needs action_bounds"):
        TaskSpec("X-v0", (InputSpec("a"),), ("u",), output_kind="continuous")
    with pytest.raises(DtccError, match="finite"):
        TaskSpec("X-v0", (InputSpec("a"),), ("u",), output_kind="continuous",
                 action_bounds=((-math.inf, 1.0),))


def test_generic_spec_from_the_spaces() -> None:
    task = get_task("Acrobot-v1")
    assert [i.name for i in task.inputs] == [f"x{i}" for i in range(6)]
    assert task.n_actions == 3 and task.output_kind == "discrete"
    assert task.inputs[4].high == pytest.approx(4 * math.pi)
    assert task.max_episode_steps == 500


def test_generic_spec_from_a_module_entry_point(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DTCC_ALLOW_IMPORT", "tests.tasks.toy_env,no_such_module_xyz")
    task = get_task("tests.tasks.toy_env:DtccToy-v0")
    assert task.n_inputs == 3 and task.actions == ("a0", "a1")
    assert task.inputs[1].high == 2.0 and math.isinf(task.inputs[2].low)
    assert task.max_episode_steps == 50
    env = task.make()
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3,)
    with pytest.raises(ConfigError, match="x2"):
        minmax_bounds(task)


def test_unknown_id_suggests_close_matches(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DTCC_ALLOW_IMPORT", "tests.tasks.toy_env,no_such_module_xyz")
    with pytest.raises(DtccError, match="did you mean CartPole-v1"):
        get_task("CartPol-v1")
    with pytest.raises(DtccError, match="unknown gymnasium environment"):
        get_task("no_such_module_xyz:Foo-v0")


def test_unsupported_spaces_are_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DTCC_ALLOW_IMPORT", "tests.tasks.toy_env,no_such_module_xyz")
    with pytest.raises(DtccError, match="not a flat Box"):
        get_task("tests.tasks.toy_env:DtccGrid-v0")


def test_minmax_maps_bounds_to_unit_interval() -> None:
    cart = get_task("CartPole-v1")
    stage = feature_stage(cart, Features("minmax"))
    assert stage((-4.8, -5.0, -0.418, -0.836)) == (0.0, 0.0, 0.0, 0.0)
    assert stage((4.8, 5.0, 0.418, 0.836)) == (1.0, 1.0, 1.0, 1.0)
    low, high = cart.scales[2]
    assert stage((0.0, 0.0, 0.1, 0.0))[2] == (0.1 - low) / (high - low)
    assert feature_stage(cart, Features("identity"))((1.0, 2.0)) == (1.0, 2.0)
    assert [(i.low, i.high) for i in program_inputs(cart, Features("minmax"))] == list(
        cart.scales)
    with pytest.raises(ConfigError, match="unknown feature stage"):
        feature_stage(cart, Features("sonar"))


def test_minmax_agrees_with_the_reference_program_semantics() -> None:
    from dtcc.ir.execute import features as reference_features
    from dtcc.ir.nodes import Action, Leaf
    from dtcc.ir.program import Outputs, Program

    lander = get_task("LunarLander-v3")
    program = Program(program_inputs(lander, Features("minmax")), Leaf(0, Action(0)),
                      Outputs("discrete", lander.actions), Features("minmax"))
    stage = feature_stage(lander, Features("minmax"))
    for k in range(50):
        obs = tuple(math.sin(0.7 * k + i) * (i + 1) for i in range(8))
        assert stage(obs) == reference_features(program, obs)
    edge = (math.inf, -math.inf, math.nan, 0.0, 1e300, -0.0, 0.5, 1.0)
    assert str(stage(edge)) == str(reference_features(program, edge))
