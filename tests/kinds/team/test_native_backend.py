"""The native team evaluator gives the PettingZoo evaluator's results, number for number.

Same jobs (random phenotypes with unmappable agents, the baseline's twelve copies of one
tree), same fitness, learned Q-values, visits, ε, kills and work; and, for a hand-made
chasing team that kills (so deaths, game ends, kill counts and the bootstrap at the time
limit are all exercised), the same episodes learning and greedy.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

pytest.importorskip("magent2")
pytest.importorskip("numba")

from dtcc.ir.parse import parse  # noqa: E402
from dtcc.kinds.team.episode import Member  # noqa: E402
from dtcc.kinds.team.evaluate import TeamEvaluator, TeamJob  # noqa: E402
from dtcc.kinds.team.iql import IQLParams, Learner  # noqa: E402
from dtcc.kinds.team.native.evaluate import NativeMember, NativeTeamEvaluator  # noqa: E402
from dtcc.kinds.team.tree import FlatTree  # noqa: E402
from dtcc.tasks.battlefield import get_task  # noqa: E402

_NEAR = (29, 26, 31, 27, 32, 28, 33, 30)
"""Enemy-presence features, left first; each one's attack is ``13 + (feature - 26)``."""


def _chain(k: int = 0) -> str:
    """Attack an adjacent enemy, else go left while enemies are left, up along a wall."""
    if k == len(_NEAR):
        return "if x[18] < 0.1 then leaf else if x[7] < 0.5 then leaf else leaf"
    return f"if x[{_NEAR[k]}] < 0.5 then {_chain(k + 1)} else leaf"


def _random_phenotype(rng: np.random.Generator, depth: int = 0) -> str:
    if depth > 3 or rng.random() < 0.3:
        return "leaf"
    return (f"if x[{rng.integers(34)}] < {rng.integers(1, 10) / 10} then "
            f"{_random_phenotype(rng, depth + 1)} else {_random_phenotype(rng, depth + 1)}")


@pytest.fixture(scope="module")
def evaluators() -> Any:
    """Both backends, 500 cycles, the thesis' IQL."""
    ref = TeamEvaluator("battlefield", 500, IQLParams())
    nat = NativeTeamEvaluator("battlefield", 500, IQLParams())
    yield ref, nat
    ref.close()
    nat.close()


def _jobs() -> list[tuple[str | None, ...]]:
    rng = np.random.default_rng(3)
    mixed = [tuple(None if rng.random() < 0.25 else _random_phenotype(rng) for _ in range(12))
             for _ in range(2)]
    return [*mixed, (_random_phenotype(rng),) * 12, (_chain(),) * 12]


@pytest.mark.parametrize("which", range(4))
def test_same_team_results(evaluators: Any, which: int) -> None:
    """Fitness, leaves (Q, visits, ε), mean kills and agent-steps are equal."""
    ref, nat = evaluators
    phenotypes = _jobs()[which]
    a = ref(TeamJob(phenotypes, np.random.SeedSequence(which), 3))
    b = nat(TeamJob(phenotypes, np.random.SeedSequence(which), 3))
    assert a == b


def fighting_plan(flat: FlatTree) -> dict[int, int]:
    """Each leaf of the chasing tree → the action that makes the team fight (shared by the
    evaluator and the CLI backend tests, so both test the same killing team)."""
    plan: dict[int, int] = {}
    for f in _NEAR:
        x = [0.0] * 34
        x[f] = 1.0
        plan[flat.leaf(x)] = 13 + f - 26
    x = [0.0] * 34
    plan[flat.leaf(x)] = 12
    x[18] = 0.5
    plan[flat.leaf(x)] = 4
    x[7] = 1.0
    plan[flat.leaf(x)] = 0
    return plan


def _team(native: bool) -> list[Member]:
    """The chasing team with Q-values that make each leaf's intended action greedy."""
    task = get_task("battlefield", 500)
    tree = parse(_chain(), task.signature)
    flat = FlatTree(tree)
    plan = fighting_plan(flat)
    out: list[Member] = []
    for _ in range(12):
        q = [[-1.0] * 21 for _ in range(flat.n_leaves)]
        for leaf, action in plan.items():
            q[leaf][action] = 1.0
        learner = Learner(q, [[0] * 21 for _ in range(flat.n_leaves)],
                          [0.05] * flat.n_leaves, IQLParams())
        out.append(NativeMember(flat, learner, tree) if native else Member(flat, learner))
    return out


@pytest.mark.parametrize("learn", [True, False])
def test_same_fighting_episodes(evaluators: Any, learn: bool) -> None:
    """A team that kills: every episode and every learned number is the same."""
    ref, nat = evaluators
    mine, theirs = _team(True), _team(False)
    a = ref.play(theirs, np.random.SeedSequence(11), 4, learn)
    b = nat.play(mine, np.random.SeedSequence(11), 4, learn)
    assert a == b
    assert sum(r.kills for r in a) > 0
    for m, t in zip(mine, theirs, strict=True):
        assert m.learner is not None and t.learner is not None
        assert (m.learner.q, m.learner.visits, m.learner.eps) == \
            (t.learner.q, t.learner.visits, t.learner.eps)
