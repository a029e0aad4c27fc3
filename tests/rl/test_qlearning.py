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
        (True, True, 0.2 + 0.5 * (2.0 + 0.9 * 3.0 - 0.2)),  # the original code's behaviour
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


def test_auto_learning_rate_is_one_over_visits() -> None:
    tables = _tables()
    params = QParams(learning_rate="auto")
    update(tables, 0, 0, 2.0, 1, True, params)  # lr 1: the initial value is forgotten
    assert tables.q[0][0] == 2.0
    update(tables, 0, 0, 4.0, 1, True, params)  # lr 1/2: the mean of the two targets
    assert tables.q[0][0] == 3.0
    update(tables, 0, 0, 6.0, 1, True, params)
    assert tables.q[0][0] == pytest.approx(4.0) and tables.visits[0][0] == 3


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
        {"decay_per": "leaf"},
    ],
)
def test_qparams_validation(kwargs: dict[str, object]) -> None:
    with pytest.raises(ConfigError):
        QParams(**kwargs)  # type: ignore[arg-type]
