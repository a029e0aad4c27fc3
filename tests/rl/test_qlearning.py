from __future__ import annotations

import numpy as np
import pytest

from dtcc.errors import ConfigError
from dtcc.rl.qlearning import (
    LeafTables,
    QParams,
    UniformStream,
    epsilon_at,
    greedy,
    select,
    update,
)


def _tables() -> LeafTables:
    return LeafTables(q=[[0.5, 0.2], [1.0, 3.0]], visits=[[0, 0], [0, 0]])


@pytest.mark.parametrize(
    ("terminated", "always_bootstrap", "expected"),
    [
        (True, False, 0.2 + 0.5 * (2.0 - 0.2)),  # terminal: target is the reward alone
        (False, False, 0.2 + 0.5 * (2.0 + 0.9 * 3.0 - 0.2)),  # truncated/ongoing: bootstrap
        (True, True, 0.2 + 0.5 * (2.0 + 0.9 * 3.0 - 0.2)),  # Algorithm 3 (the default)
    ],
)
def test_bellman_update_on_a_hand_made_transition(
        terminated: bool, always_bootstrap: bool, expected: float) -> None:
    tables = _tables()
    params = QParams(learning_rate=0.5, discount=0.9, always_bootstrap=always_bootstrap)
    update(tables, 0, 1, 2.0, 1, terminated, params)
    assert tables.q[0][1] == pytest.approx(expected)
    assert tables.q[0][0] == 0.5 and tables.q[1] == [1.0, 3.0]
    assert tables.visits == [[0, 1], [0, 0]]


def test_terminal_step_bootstraps_by_default_as_algorithm_3() -> None:
    tables = _tables()
    update(tables, 0, 1, 2.0, 1, True, QParams(learning_rate=0.5, discount=0.9))
    assert tables.q[0][1] == pytest.approx(0.2 + 0.5 * (2.0 + 0.9 * 3.0 - 0.2))


def test_auto_learning_rate_textbook_is_one_over_visits() -> None:
    tables = _tables()
    params = QParams(learning_rate="auto", visit_offset=0, always_bootstrap=False)
    update(tables, 0, 0, 2.0, 1, True, params)  # lr 1: the initial value is forgotten
    assert tables.q[0][0] == 2.0
    update(tables, 0, 0, 4.0, 1, True, params)  # lr 1/2: the mean of the two targets
    assert tables.q[0][0] == 3.0
    update(tables, 0, 0, 6.0, 1, True, params)
    assert tables.q[0][0] == pytest.approx(4.0) and tables.visits[0][0] == 3


def test_auto_learning_rate_of_the_thesis_code_starts_at_one_half() -> None:
    # The thesis code's counter starts at 1 and is bumped when the action is chosen: the
    # v-th update uses 1/(v + 1), so the first one keeps half of Q0 (0.5 here).
    tables = _tables()
    params = QParams(learning_rate="auto", always_bootstrap=False)
    assert params.visit_offset == 1
    update(tables, 0, 0, 2.0, 1, True, params)
    assert tables.q[0][0] == 0.5 + 0.5 * (2.0 - 0.5)
    update(tables, 0, 0, 4.0, 1, True, params)  # lr 1/3
    assert tables.q[0][0] == pytest.approx(1.25 + (4.0 - 1.25) / 3)
    assert tables.visits[0][0] == 2


def test_epsilon_decay_schedule() -> None:
    params = QParams(epsilon=1.0, epsilon_decay=0.99)
    assert epsilon_at(params, 0) == 1.0
    assert epsilon_at(params, 10) == pytest.approx(0.99 ** 10)
    assert epsilon_at(QParams(epsilon=0.05), 500) == 0.05


def test_select_and_ties() -> None:
    assert greedy([1.0, 3.0, 3.0]) == 1  # ties go to the lowest index
    assert greedy([2.0, 2.0]) == 0
    row = [0.0, 5.0, 1.0]
    assert select(row, 0.3, 0.5) == 1  # u >= ε: greedy
    assert select(row, 0.3, 0.05) == 0 and select(row, 0.3, 0.15) == 1
    assert select(row, 0.3, 0.29999) == 2  # explored action spreads u/ε over the actions
    assert select(row, 0.0, 0.0) == 1


def test_random_ties_use_the_exploit_share_of_the_same_uniform() -> None:
    tied = [3.0, 1.0, 3.0, 3.0]  # maxima at 0, 2, 3
    # ε = 0.2: (u - 0.2) / 0.8 in [0, 1/3) -> 0, [1/3, 2/3) -> 2, [2/3, 1) -> 3
    assert [select(tied, 0.2, u) for u in (0.2, 0.4, 0.5, 0.8, 0.99)] == [0, 0, 2, 3, 3]
    assert [select(tied, 0.2, u, "first") for u in (0.2, 0.5, 0.99)] == [0, 0, 0]
    assert select([0.0, 0.0], 0.0, 0.75) == 1 and select([0.0, 0.0], 0.0, 0.75, "first") == 0
    assert select([1.0, 2.0], 0.0, 0.0) == 1  # no tie: argmax whatever u is


def test_random_ties_are_uniform_over_the_tied_actions() -> None:
    u = np.random.default_rng(1).random(30_000).tolist()
    picks = [select([0.0, 0.0, 0.0, -1.0], 0.1, x) for x in u if x >= 0.1]
    shares = np.bincount(picks, minlength=4) / len(picks)
    assert shares[3] == 0.0 and np.allclose(shares[:3], 1 / 3, atol=0.015)


def test_uniform_stream_is_deterministic_and_batched() -> None:
    a = UniformStream(np.random.default_rng(7))
    b = np.random.default_rng(7).random(3000).tolist()
    assert [a.next() for _ in range(3000)] == b


def test_initial_values() -> None:
    rng = np.random.default_rng(0)
    tables = LeafTables.create(3, 4, QParams(q_low=-1.0, q_high=1.0), rng)
    values = [v for row in tables.q for v in row]
    assert len(values) == 12 and all(-1.0 <= v < 1.0 for v in values) and len(set(values)) == 12
    const = LeafTables.create(2, 3, QParams(q_low=0.0, q_high=0.0), rng)
    assert const.q == [[0.0] * 3] * 2 and const.visits == [[0] * 3] * 2


@pytest.mark.parametrize(
    "kwargs",
    [
        {"epsilon": 1.5}, {"epsilon": -0.1}, {"epsilon_decay": 0.0}, {"epsilon_decay": 1.1},
        {"learning_rate": 0.0}, {"learning_rate": "fast"}, {"learning_rate": 2.0},
        {"discount": 1.5}, {"q_low": 1.0, "q_high": -1.0}, {"q_low": float("nan")},
        {"decay_per": "leaf"}, {"ties": "lowest"}, {"visit_offset": -1},
        {"visit_offset": 0.5}, {"always_bootstrap": 1}, {"learning_rate": True},
    ],
)
def test_qparams_validation(kwargs: dict[str, object]) -> None:
    with pytest.raises(ConfigError):
        QParams(**kwargs)  # type: ignore[arg-type]
