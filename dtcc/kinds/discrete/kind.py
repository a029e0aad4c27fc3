"""The discrete kind's registration: GE + Q-learning leaves on a gymnasium task (chapter 3)."""

from __future__ import annotations

from typing import Any

from dtcc.kinds.policies import gymnasium_kind

__all__ = ["KIND"]


def _search(*args: Any, **options: Any) -> Any:
    from dtcc.kinds.discrete.run import evolve

    return evolve(*args, **options)


KIND = gymnasium_kind(
    "discrete", "a decision tree whose leaves Q-learn discrete actions (GE, Algorithm 1)",
    ("task", "grammar", "ge", "qlearning", "fitness", "test", "run"), _search)
