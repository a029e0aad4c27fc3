"""``dtcc explain``: why a policy answers what it does for one observation."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from dtcc.kinds.registry import review_policy
from dtcc.review.explain import Explanation, explain

__all__ = ["register", "text"]


def text(result: Explanation) -> str:
    """The explanation as numbered lines: each test as taken, then its counterfactuals."""
    lines = [f"answer: {result.answer} (leaf {result.leaf})"]
    for number, reason in enumerate(result.path, 1):
        lines.append(f"{number}. {reason.words}   [{reason.test}: "
                     f"{'true' if reason.holds else 'false'}]")
        lines += [f"   - {flip.words}" for flip in reason.counterfactuals]
    if not result.path:
        lines.append("the tree is a single leaf: every observation gets this answer")
    return "\n".join(lines)


def _explain(
    policy_path: Path = typer.Argument(..., metavar="POLICY",
                                       help="A *.policy.json or *.team.json file."),
    observation: list[float] = typer.Argument(..., metavar="OBS...",
                                              help="The raw observation, in the task's order."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    agent: str | None = typer.Option(None, "--agent", help="Team files: the agent whose "
                                     "tree to read (over the 34 stage features)."),
) -> None:
    """The path an observation takes, in words, and the one-input changes that flip it.

    A vision pipeline's observation is its stage's outputs (the kernels' coordinates); a
    team agent's, the 34 battlefield features.
    """
    result = explain(review_policy(policy_path, agent), observation)
    if as_json:
        typer.echo(json.dumps(result.to_json(), allow_nan=False, ensure_ascii=False))
    else:
        typer.echo(text(result))


def register(app: typer.Typer) -> None:
    """Add ``explain`` to the CLI."""
    app.command("explain", context_settings={"ignore_unknown_options": True})(_explain)
