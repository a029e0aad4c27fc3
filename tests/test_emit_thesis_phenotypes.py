"""Emitted Python and C equal the reference on phenotypes of the thesis grammars."""

import numpy as np
import pytest

from dtcc.grammar import load
from dtcc.ir import parse
from dtcc.ir.nodes import Action, Leaf, Split, Tree
from dtcc.ir.program import Features, Outputs, Program
from dtcc.policy import Policy
from dtcc.resources import grammar_path
from dtcc.tasks import get_task, program_inputs
from tests.emit.harness import expected, first_difference, observations, run_c, run_python

CASES = [
    ("cartpole_orthogonal", "CartPole-v1", "identity"),
    ("cartpole_oblique", "CartPole-v1", "minmax"),
    ("mountaincar_orthogonal", "MountainCar-v0", "identity"),
    ("mountaincar_oblique", "MountainCar-v0", "minmax"),
    ("lunarlander_oblique", "LunarLander-v3", "minmax"),
]


def _resolve(tree: Tree, n_actions: int) -> Tree:
    match tree:
        case Leaf(id=i):
            return Leaf(i, Action(i % n_actions))
        case Split(test=t, then=a, other=b):
            return Split(t, _resolve(a, n_actions), _resolve(b, n_actions))
        case _:
            raise TypeError(type(tree).__name__)


def _policy(grammar: str, env: str, features: str, seed: int) -> Policy:
    task = get_task(env)
    text = load(grammar_path(grammar)).sample(np.random.default_rng(seed), max_depth=8)
    tree = _resolve(parse(text, task.signature), task.n_actions)
    stage = Features(features)
    program = Program(program_inputs(task, stage), tree, Outputs("discrete", task.actions),
                      stage, task_id=task.id)
    return Policy(program)


@pytest.mark.e2e
@pytest.mark.c_lang
@pytest.mark.parametrize(("grammar", "env", "features"), CASES, ids=[c[0] for c in CASES])
def test_thesis_phenotypes_compile_exactly(grammar: str, env: str, features: str) -> None:
    policy = _policy(grammar, env, features, seed=11)
    rows = observations(policy.program, n=10_000, seed=3)
    want = expected(policy, rows)
    assert first_difference(run_python(policy, rows), want, rows) is None
    assert first_difference(run_c(policy, rows), want, rows) is None
