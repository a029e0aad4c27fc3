"""The discrete kind's registration: GE + Q-learning leaves on a gymnasium task (chapter 3)."""

from __future__ import annotations

from typing import Any

from dtcc.kinds.policies import claims_gymnasium, render_policy, simplify_policy, test_policy_file
from dtcc.kinds.registry import RunKind, RunRequest, single_policy

__all__ = ["KIND"]


def _search(*args: Any, **options: Any) -> Any:
    from dtcc.kinds.discrete.run import evolve

    return evolve(*args, **options)


def _configure(request: RunRequest) -> Any:
    from dtcc.kinds.gymnasium import configure_gymnasium

    return configure_gymnasium(request, _search)


KIND = RunKind(
    name="discrete",
    evolves="a decision tree whose leaves Q-learn discrete actions (GE, Algorithm 1)",
    sections=("task", "grammar", "ge", "qlearning", "fitness", "test", "run"),
    metrics=("min", "max", "solved_share", "solved", "threshold", "noise"),
    targets=("python", "c", "markdown"),
    configure=_configure,
    claims=lambda artifact: claims_gymnasium(artifact, "discrete"),
    test=test_policy_file,
    render=render_policy,
    simplify=simplify_policy,
    review=single_policy,
    searcher=_search,
)
