from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

from dtcc.errors import DtccError
from dtcc.ir.interpret import interpret
from dtcc.ir.nodes import Action, BinOp, Compare, Const, Leaf, Learned, Split, Tree, Var
from dtcc.ir.walk import leaves
from dtcc.passes.visits import visits
from dtcc.rl import episode_seeds, evaluate_greedy
from dtcc.tasks import get_task
from tests.passes.helpers import examples
from tests.strategies import trees

CART = get_task("CartPole-v1")
INNER = Split(Compare("<", BinOp("+", Var(2), Var(3)), Const(0.0)),
              Leaf(1, Action(0)), Leaf(2, Action(1)))
# |θ| never exceeds 0.42 rad before the episode ends, so the first test is never true.
UNREACHABLE = Split(Compare(">", Var(2), Const(1.0)), Leaf(0, Action(1)), INNER)


def _visited_observations(tree: Tree, episodes: int, seed: int) -> list[tuple[float, ...]]:
    """Every observation the greedy test episodes of ``visits`` see (same seeds)."""
    env, seen = CART.make(), []
    for env_seed in episode_seeds(seed, episodes, "test"):
        obs, _ = env.reset(seed=env_seed)
        done = False
        while not done:
            point = tuple(obs.tolist())
            seen.append(point)
            output = interpret(tree, point).output
            assert isinstance(output, Action)
            obs, _, terminated, truncated, _ = env.step(output.k)
            done = terminated or truncated
    env.close()
    return seen


def test_unreachable_branch_is_removed_and_leaves_renumbered() -> None:
    pruned, coverage = visits(UNREACHABLE, CART, 3, seed=0)
    assert pruned == Split(INNER.test, Leaf(0, Action(0)), Leaf(1, Action(1)))
    assert set(coverage) == {0, 1} and sum(coverage.values()) == pytest.approx(1.0)
    assert min(coverage.values()) > 0.3  # the two sides alternate


def test_decision_unchanged_on_the_visited_region() -> None:
    pruned, _ = visits(UNREACHABLE, CART, 3, seed=5)
    for point in _visited_observations(UNREACHABLE, 3, 5):
        assert interpret(pruned, point).output == interpret(UNREACHABLE, point).output
    assert (evaluate_greedy(pruned, None, CART, 3, 5).returns
            == evaluate_greedy(UNREACHABLE, None, CART, 3, 5).returns)


@settings(max_examples=examples(25), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(trees(n_inputs=4, kind="classes", n_outputs=2, max_leaves=8))
def test_random_trees_keep_their_visited_decisions(tree: Tree) -> None:
    pruned, coverage = visits(tree, CART, 2, seed=1)
    assert len(leaves(pruned)) <= len(leaves(tree))
    assert sorted(coverage) == [leaf.id for leaf in leaves(pruned)]
    assert all(share > 0 for share in coverage.values())
    for point in _visited_observations(tree, 2, 1):
        assert interpret(pruned, point).output == interpret(tree, point).output


def test_learned_leaves_need_their_actions() -> None:
    learned = Split(INNER.test, Leaf(0, Learned()), Leaf(1, Learned()))
    with pytest.raises(DtccError, match="learned"):
        visits(learned, CART, 1, seed=0)
    pruned, _ = visits(learned, CART, 1, seed=0, leaf_actions={0: 0, 1: 1})
    assert pruned == Split(INNER.test, Leaf(0, Action(0)), Leaf(1, Action(1)))
    single, coverage = visits(Leaf(0, Action(1)), CART, 1, seed=0)
    assert single == Leaf(0, Action(1)) and coverage == {0: 1.0}
