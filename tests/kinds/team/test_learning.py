"""IQL leaves and the 70th-percentile fitness, against numbers worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.errors import ConfigError
from dtcc.kinds.team.evaluate import percentile70
from dtcc.kinds.team.iql import IQLParams, Learner


def test_epsilon_is_per_leaf_and_floored() -> None:
    learner = Learner.create(2, 3, IQLParams(), np.random.default_rng(0))
    for _ in range(400):
        learner.choose(0, 0.99, 0)
    assert learner.eps[0] == pytest.approx(0.05)
    assert learner.eps[1] == 1.0
    learner.choose(1, 0.5, 2)  # eps was 1: explores with the given random action
    assert learner.eps[1] == pytest.approx(0.99)


def test_update_uses_one_over_visits_and_gamma() -> None:
    learner = Learner([[0.5, -0.5], [1.0, 0.2]], [[0, 0], [0, 0]], [1.0, 1.0], IQLParams())
    learner.update(0, 1, 1.0, 1)  # v = 1: Q = r + 0.9 * max Q(next) = 1.9
    assert learner.q[0][1] == pytest.approx(1.9)
    learner.update(0, 1, 0.0, None)  # v = 2, death: target 0 -> Q = 1.9 + (0 - 1.9) / 2
    assert learner.q[0][1] == pytest.approx(0.95)
    assert learner.visits[0] == [0, 2]
    assert learner.greedy(1) == 0


def test_q_starts_uniform_in_minus_one_one() -> None:
    q = np.array(Learner.create(50, 21, IQLParams(), np.random.default_rng(1)).q)
    assert q.min() >= -1 and q.max() <= 1 and q.min() < -0.9 and q.max() > 0.9


def test_seventh_decile_midpoint() -> None:
    assert percentile70([float(v) for v in range(1, 11)]) == 7.5  # between the 7th and 8th
    assert percentile70([4.0, 0.0, 2.0, 1.0, 3.0]) == 2.5  # rank 2.8: midpoint of 2 and 3


def test_bad_iql_values_name_their_key() -> None:
    with pytest.raises(ConfigError, match="iql.discount"):
        IQLParams(discount=1.5)


def test_the_team_examples_load_with_table_6_3() -> None:
    from pathlib import Path

    from dtcc.kinds.team.config import load_team_config

    examples = Path(__file__).resolve().parents[3] / "examples"
    full = load_team_config(examples / "battlefield.toml")
    assert (full.ge.n_p, full.run.generations, full.team.episodes) == (60, 40, 400)
    assert (full.ge.p_x, full.ge.p_m, full.ge.p_c, full.ge.tournament) == (0.4, 0.8, 0.05, 3)
    assert full.ge.genotype_length == 500 and full.team.mode == "coevolution"
    single = load_team_config(examples / "battlefield_single.toml")
    assert single.team.mode == "single" and single.ge.n_p == 60
    quick = load_team_config(examples / "quick" / "battlefield.toml")
    # The quick scale keeps Table 6.3's operators and long evaluations (IQL leaves only start
    # to kill after ~100 episodes of one), on this machine's 2 cores.
    assert quick.run.workers == 2 and quick.test.episodes == 100 and quick.team.episodes >= 100
    assert (quick.ge.p_x, quick.ge.p_m, quick.ge.p_c, quick.ge.tournament) == (0.4, 0.8, 0.05, 3)
