from __future__ import annotations

import statistics

import numpy as np
import pytest

from dtcc.errors import ConfigError, DtccError
from dtcc.ir.nodes import Action, BinOp, Compare, Const, Leaf, Learned, Split, Tree, Var
from dtcc.ir.program import Features
from dtcc.rl import (
    INVALID_FITNESS,
    EarlyStopping,
    Evaluator,
    QParams,
    TrainResult,
    episode_seeds,
    evaluate_greedy,
    generator,
    resolve_leaves,
    train,
)
from dtcc.rl.closure import compile_tree
from dtcc.rl.qlearning import LeafTables, UniformStream, epsilon_at, select, update
from dtcc.tasks import TaskSpec, get_task

CART = get_task("CartPole-v1")
SUM = BinOp("+", Var(2), Var(3))  # θ + ω: a known-good CartPole test


def _split(test: Compare, then: Tree, other: Tree) -> Split:
    return Split(test, then, other)


GOOD = _split(Compare("<", SUM, Const(0.0)), Leaf(0, Action(0)), Leaf(1, Action(1)))
LEARNED = _split(Compare("<", SUM, Const(0.0)), Leaf(0, Learned()), Leaf(1, Learned()))
OMEGA = _split(Compare("<", Var(3), Const(0.0)), Leaf(0, Learned()), Leaf(1, Learned()))


def _reference_train(tree: Tree, task: TaskSpec, params: QParams, n: int, seed: int
                     ) -> tuple[list[float], LeafTables]:
    """Algorithm 3 written plainly with the reference select/update, for replay."""
    rng = generator(seed, "q")
    tables = LeafTables.create(2, task.n_actions, params, rng)
    uniforms, policy = UniformStream(rng), compile_tree(tree)
    env, returns = task.make(), []
    epsilon = params.epsilon
    for k, env_seed in enumerate(episode_seeds(seed, n, "train")):
        obs, _ = env.reset(seed=env_seed)
        leaf, total, done = policy(tuple(obs.tolist())), 0.0, False
        if params.decay_per == "episode":
            epsilon = epsilon_at(params, k)
        while not done:
            action = select(tables.q[leaf], epsilon, uniforms.next(), params.ties)
            obs, reward, terminated, truncated, _ = env.step(action)
            nxt = policy(tuple(obs.tolist()))
            update(tables, leaf, action, float(reward), nxt, terminated, params)
            if params.decay_per == "step":
                epsilon *= params.epsilon_decay
            leaf, total, done = nxt, total + float(reward), terminated or truncated
        returns.append(total)
    env.close()
    return returns, tables


@pytest.mark.parametrize(
    ("task_id", "params", "n"),
    [
        ("CartPole-v1", QParams(), 12),  # terminations
        ("CartPole-v1", QParams(always_bootstrap=False, ties="first"), 12),
        ("CartPole-v1", QParams(learning_rate="auto", epsilon=0.5), 8),
        ("CartPole-v1", QParams(learning_rate="auto", visit_offset=0, epsilon=0.5), 8),
        ("CartPole-v1", QParams(epsilon=1.0, epsilon_decay=0.7, q_low=0.0, q_high=0.0), 8),
        # Q0 = 0 and a slow ε decay: many exact ties, broken at random by the thesis default
        ("CartPole-v1", QParams(epsilon=0.3, learning_rate="auto", q_low=0.0, q_high=0.0), 8),
        ("CartPole-v1", QParams(epsilon=0.0, learning_rate=0.5, q_low=0.0, q_high=0.0,
                                ties="first"), 4),
        ("CartPole-v1", QParams(epsilon=1.0, epsilon_decay=0.99, decay_per="step"), 8),
        ("MountainCar-v0", QParams(epsilon=0.3), 2),  # truncations at 200 steps
    ],
)
def test_fast_loop_replays_the_reference_math(task_id: str, params: QParams, n: int) -> None:
    task = get_task(task_id)
    tree = OMEGA if task.n_inputs == 4 else _split(
        Compare("<", Var(1), Const(0.0)), Leaf(0, Learned()), Leaf(1, Learned()))
    result = train(tree, task, params, n, 3)
    returns, tables = _reference_train(tree, task, params, n, 3)
    assert list(result.returns) == returns
    assert [list(r) for r in result.q] == tables.q
    assert [list(r) for r in result.visits] == tables.visits
    assert result.steps == sum(sum(r) for r in tables.visits)
    assert result.fitness == statistics.fmean(returns)


def test_known_good_tree_balances_the_pole() -> None:
    result = evaluate_greedy(GOOD, None, CART, 5, seed=0)
    assert result.mean >= 400 and result.min >= 300
    assert sum(result.leaf_visits.values()) == result.steps == sum(result.returns)
    assert result.solved_share == sum(r >= 475 for r in result.returns) / 5
    assert result.solved == (result.mean >= 475)
    assert result.std == pytest.approx(float(np.std(result.returns)))


def test_training_learns_the_right_actions() -> None:
    # Q starts at 0 everywhere, so the untrained greedy policy pushes left in both leaves.
    # dtcc's variant: no bootstrap from the failure state (with it, i.e. Algorithm 3, the
    # fall looks as valuable as balancing and only 3 of 12 seeds learn this in 60 episodes).
    params = QParams(learning_rate=0.1, epsilon=0.1, discount=0.99, q_low=0.0, q_high=0.0,
                     always_bootstrap=False, ties="first")
    assert evaluate_greedy(LEARNED, {0: 0, 1: 0}, CART, 3, seed=0).mean < 50
    learned = 0
    for seed in range(6):
        result = train(LEARNED, CART, params, 60, seeds=seed)
        test = evaluate_greedy(LEARNED, result.leaf_actions(), CART, 3, seed=seed)
        if result.leaf_actions() == {0: 0, 1: 1}:  # θ + ω < 0: push left, else right
            assert test.mean >= 400
            learned += 1
    assert learned >= 3


def test_fitness_is_deterministic_and_seed_dependent() -> None:
    with Evaluator(CART, QParams(epsilon=0.2), n_episodes=5) as evaluator:
        first = evaluator.train(OMEGA, 11)
        evaluator.train(LEARNED, 99)  # another tree in between leaves no trace
        again = evaluator.train(OMEGA, 11)
        other = evaluator.train(OMEGA, 12)
        assert first == again
        assert first.returns != other.returns
        assert evaluator.fitness(None, 11) == INVALID_FITNESS == -1000.0
        assert evaluator.fitness(OMEGA, 11) == first.fitness
        assert evaluator.fitness(OMEGA, np.random.SeedSequence(11)) == first.fitness


def test_train_and_test_seeds_are_disjoint() -> None:
    roots: list[int | np.random.SeedSequence] = [0, 1, 12345, np.random.SeedSequence(7).spawn(3)[2]]
    for root in roots:
        tr, te = episode_seeds(root, 2000, "train"), episode_seeds(root, 2000, "test")
        assert not set(tr) & set(te)
        assert all(s < 2**63 for s in tr) and all(2**63 <= s < 2**64 for s in te)
        assert len(set(tr)) == 2000
    seq = np.random.SeedSequence(5)
    assert episode_seeds(seq, 3, "train") == episode_seeds(seq, 3, "train")  # not mutated
    assert episode_seeds(5, 3, "train") != episode_seeds(6, 3, "train")


def test_early_stopping_rule() -> None:
    rule = EarlyStopping(delta=2)
    assert not rule.should_stop([5, 5, 4])  # not at a multiple of Δ
    assert not rule.should_stop([5, 5])  # the first window has nothing to compare with
    assert rule.should_stop([5, 5, 4, 5])  # 4.5 < 5
    assert not rule.should_stop([5, 5, 5, 5])
    assert not rule.should_stop([9, 9, 1, 1, 3, 3])  # the last two windows only: 3 > 1
    with pytest.raises(ConfigError):
        EarlyStopping(delta=0)


def test_early_stopping_triggers_in_training() -> None:
    single = Leaf(0, Learned())  # a one-leaf tree: returns only fluctuate
    stopping = EarlyStopping(delta=3)
    result = train(single, CART, QParams(epsilon=0.5), 300, 4, stopping)
    n = len(result.returns)
    assert result.stopped_early and n < 300 and n % 3 == 0
    assert stopping.should_stop(result.returns)
    assert not any(stopping.should_stop(result.returns[:k]) for k in range(n))
    # Algorithm 3 (the default): the mean of every episode run, not of the last window.
    assert stopping.score == "all" and result.fitness == statistics.fmean(result.returns)
    assert result.fitness != statistics.fmean(result.returns[-3:])
    window = EarlyStopping(delta=3, score="window")
    assert train(single, CART, QParams(epsilon=0.5), 300, 4, window).fitness == (
        statistics.fmean(result.returns[-3:]))
    with pytest.raises(ConfigError, match="must be one of all, window"):
        EarlyStopping(delta=3, score="last")  # type: ignore[arg-type]


def test_fixed_leaves_keep_their_action_while_learning() -> None:
    mixed = _split(Compare("<", SUM, Const(0.0)), Leaf(0, Action(0)), Leaf(1, Learned()))
    result = train(mixed, CART, QParams(epsilon=1.0), 5, 0)
    assert result.visits[0][1] == 0 and result.visits[0][0] > 0
    assert result.visits[1][0] > 0 and result.visits[1][1] > 0


def test_noise_and_features() -> None:
    clean = evaluate_greedy(GOOD, None, CART, 3, seed=1)
    noisy = evaluate_greedy(GOOD, None, CART, 3, seed=1, noise_sigma=0.5)
    assert noisy.returns != clean.returns
    assert noisy == evaluate_greedy(GOOD, None, CART, 3, seed=1, noise_sigma=0.5)
    raw = _split(Compare("<", Var(2), Const(0.0)), Leaf(0, Action(0)), Leaf(1, Action(1)))
    scaled = _split(Compare("<", Var(2), Const(0.5)), Leaf(0, Action(0)), Leaf(1, Action(1)))
    minmax = evaluate_greedy(scaled, None, CART, 3, seed=1, features=Features("minmax"))
    assert minmax.returns == evaluate_greedy(raw, None, CART, 3, seed=1).returns


def test_clear_errors() -> None:
    with Evaluator(get_task("MountainCarContinuous-v0")) as evaluator, pytest.raises(
            DtccError, match="needs an action table"):
        evaluator.train(LEARNED, 0)
    with pytest.raises(DtccError, match="takes no action table"):
        train(LEARNED, CART, QParams(), 1, 0, table=((1.0,),))
    with pytest.raises(DtccError, match="leaf 1 is learned"):
        evaluate_greedy(LEARNED, {0: 1}, CART, 1, 0)
    with pytest.raises(DtccError, match="not a discrete action"):
        train(_split(Compare("<", SUM, Const(0.0)), Leaf(0, Action(5)), Leaf(1, Learned())),
              CART, QParams(), 1, 0)
    assert resolve_leaves(LEARNED, {0: 1, 1: 0}) == _split(
        Compare("<", SUM, Const(0.0)), Leaf(0, Action(1)), Leaf(1, Action(0)))


def test_lunar_lander_thesis_setup_runs() -> None:
    # Table 3.6 (oblique, LunarLander): ε0 = 1, ε_k = 0.99^k ε0, Q0 = 0, α = 1/v, ES.
    lander = get_task("LunarLander-v3")
    weights = [0.3, -0.2, 0.1, 0.5, -0.4, 0.2, 0.0, 0.1]
    dot = Const(0.0)
    for i, w in enumerate(weights):
        term = BinOp("*", Const(w), Var(i))
        dot = term if i == 0 else BinOp("+", dot, term)  # type: ignore[assignment]
    tree = _split(Compare("<", dot, Const(0.0)), Leaf(0, Learned()), Leaf(1, Learned()))
    params = QParams(epsilon=1.0, epsilon_decay=0.99, learning_rate="auto", q_low=0.0,
                     q_high=0.0)
    result = train(tree, lander, params, 6, 0, EarlyStopping(delta=2),
                   features=Features("minmax"))
    assert 4 <= len(result.returns) <= 6 and len(result.returns) % 2 == 0
    assert len(result.q) == 2 and all(len(row) == 4 for row in result.q)
    assert result.steps == sum(map(sum, result.visits)) > 0
    assert result.fitness == statistics.fmean(result.returns)


def test_random_ties_come_from_the_episode_seed_and_spread_over_the_actions() -> None:
    # Q0 = 0 and ε = 0: the one leaf's first choice is a pure tie. With ties "first" it is
    # always action 0 (pushing left for good, as unvisited LunarLander leaves did); at
    # random it depends on the seed -- and only on it.
    params = QParams(epsilon=0.0, learning_rate="auto", q_low=0.0, q_high=0.0)
    lowest = QParams(epsilon=0.0, learning_rate="auto", q_low=0.0, q_high=0.0, ties="first")
    one_leaf = Leaf(0, Learned())

    def first_action(result: TrainResult) -> int:
        return 0 if result.visits[0][0] else 1

    assert {first_action(train(one_leaf, CART, lowest, 1, s)) for s in range(8)} == {0}
    runs = [train(one_leaf, CART, params, 1, s) for s in range(8)]
    assert {first_action(r) for r in runs} == {0, 1}
    with Evaluator(CART, params, n_episodes=1) as evaluator:  # a worker's reused evaluator
        evaluator.train(OMEGA, 99)
        assert [evaluator.train(one_leaf, s) for s in range(8)] == runs
