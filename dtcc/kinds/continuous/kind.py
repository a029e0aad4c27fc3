"""The continuous kind's registration: trees × action sets by co-evolution (chapter 4)."""

from __future__ import annotations

from typing import Any

from dtcc.kinds.policies import claims_gymnasium, render_policy, simplify_policy, test_policy_file
from dtcc.kinds.registry import RunKind, RunRequest, single_policy

__all__ = ["KIND"]


def _search(*args: Any, **options: Any) -> Any:
    from dtcc.kinds.continuous.loop import coevolve

    return coevolve(*args, **options)


def _configure(request: RunRequest) -> Any:
    from dtcc.kinds.gymnasium import configure_gymnasium

    return configure_gymnasium(request, _search)


KIND = RunKind(
    name="continuous",
    evolves="a decision tree whose leaves Q-learn slots of a co-evolved action set "
            "(GE + UMDA_c, Algorithm 4)",
    sections=("task", "grammar", "ge", "qlearning", "fitness", "test", "run", "coevo"),
    metrics=("min", "max", "solved_share", "solved", "threshold", "noise"),
    targets=("python", "c", "markdown"),
    configure=_configure,
    claims=lambda artifact: claims_gymnasium(artifact, "continuous"),
    test=test_policy_file,
    render=render_policy,
    simplify=simplify_policy,
    review=single_policy,
    searcher=_search,
)
