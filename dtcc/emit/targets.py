"""The one entry point of the emitters: ``render(policy, target, name)``.

Targets are a registry dict, so adding one is a new module plus one line here (and its
templates, golden test and end-to-end executor, STYLE rule 5).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Final

from dtcc.emit.c import emit_c
from dtcc.emit.common import resolve
from dtcc.emit.markdown import emit_markdown
from dtcc.emit.python import emit_python
from dtcc.errors import DtccError
from dtcc.ir.program import Program
from dtcc.policy import Policy

__all__ = ["TARGETS", "render", "resolve"]

Emitter = Callable[[Policy, Program, str], dict[str, str]]

TARGETS: Final[dict[str, Emitter]] = {
    "python": emit_python,
    "c": emit_c,
    "markdown": emit_markdown,
}


def render(policy: Policy, target: str, name: str = "policy") -> dict[str, str]:
    """Render ``policy`` for ``target``; returns file name -> text, nothing written.

    Args:
        policy: The policy; its ``Learned()`` leaves must have an action in ``leaves``.
        target: One of ``TARGETS`` (``python``, ``c``, ``markdown``).
        name: Base name of the files and, in code, of the module or C prefix.

    Raises:
        DtccError: unknown target, invalid name, unresolved leaves, or a program the target
            cannot express.
    """
    emitter = TARGETS.get(target)
    if emitter is None:
        raise DtccError("--target", f"unknown target {target!r} (known: {', '.join(TARGETS)})")
    return emitter(policy, resolve(policy), name)
