"""The continuous kind's registration: trees × action sets by co-evolution (chapter 4)."""

from __future__ import annotations

from typing import Any

from dtcc.kinds.policies import gymnasium_kind

__all__ = ["KIND"]


def _search(*args: Any, **options: Any) -> Any:
    from dtcc.kinds.continuous.loop import coevolve

    return coevolve(*args, **options)


KIND = gymnasium_kind(
    "continuous", "a decision tree whose leaves Q-learn slots of a co-evolved action set "
    "(GE + UMDA_c, Algorithm 4)",
    ("task", "grammar", "ge", "qlearning", "fitness", "test", "run", "coevo"), _search)
