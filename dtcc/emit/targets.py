"""The one entry point of the emitters: ``render(subject, target, name)``.

Targets are a registry dict, so adding one is a new module plus one line here (and its
templates, golden test and end-to-end executor, STYLE rule 5). Each target has two layouts:
a policy whose stage is printed input by input (identity, min-max: ``Target.policy``), and
a deployment whose stage has templates of its own (a vision pipeline, a team:
``Target.staged``). ``render`` picks the layout from the registered stage, so every kind
goes through this one function.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Final

from dtcc.emit.c import emit_c
from dtcc.emit.common import resolve
from dtcc.emit.deploy import Deployable, Deployment, of_policy
from dtcc.emit.markdown import emit_markdown, emit_staged_markdown
from dtcc.emit.python import emit_python
from dtcc.emit.staged import emit_staged_c, emit_staged_python
from dtcc.errors import DtccError
from dtcc.ir.features import stage_for
from dtcc.ir.program import Program
from dtcc.policy import Policy

__all__ = ["TARGETS", "Target", "render", "resolve"]


@dataclass(frozen=True)
class Target:
    """One target's two layouts (see the module docstring)."""

    policy: Callable[[Policy, Program, str], dict[str, str]]
    staged: Callable[[Deployment, str], dict[str, str]]


TARGETS: Final[dict[str, Target]] = {
    "python": Target(emit_python, emit_staged_python),
    "c": Target(emit_c, emit_staged_c),
    "markdown": Target(emit_markdown, emit_staged_markdown),
}


def _resolved(deployment: Deployment) -> Deployment:
    """Every member with its learned leaves fixed to their recorded actions."""
    from dataclasses import replace

    members = tuple(replace(m, policy=replace(m.policy, program=resolve(m.policy)))
                    for m in deployment.members)
    return replace(deployment, members=members)


def render(subject: Policy | Deployable, target: str, name: str = "policy") -> dict[str, str]:
    """Render ``subject`` for ``target``; returns file name -> text, nothing written.

    Args:
        subject: A policy (its ``Learned()`` leaves must have an action in ``leaves``), or
            another artefact that knows its ``deployment()`` (a team).
        target: One of ``TARGETS`` (``python``, ``c``, ``markdown``).
        name: Base name of the files and, in code, of the module or C prefix.

    Raises:
        DtccError: unknown target, invalid name, unresolved leaves, or a program the target
            cannot express.
    """
    chosen = TARGETS.get(target)
    if chosen is None:
        raise DtccError("--target", f"unknown target {target!r} (known: {', '.join(TARGETS)})")
    if isinstance(subject, Policy):
        program = resolve(subject)
        if subject.stage is None and stage_for(subject.stage_kind).code(
                program.inputs).block is None:
            return chosen.policy(subject, program, name)
        return chosen.staged(of_policy(subject, program), name)
    return chosen.staged(_resolved(subject.deployment()), name)
