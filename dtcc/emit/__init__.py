"""Emitters: a policy to dependency-free Python, C99, and a Markdown rule sheet.

``render(policy, target, name)`` returns the files as text; ``dtcc compile`` writes them.
The names load lazily: ``dtcc.ir.text`` imports ``dtcc.emit.printers``, and the emitters
import the IR, so an eager import here would be a cycle.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from dtcc.emit.common import resolve
    from dtcc.emit.targets import TARGETS, render

__all__ = ["TARGETS", "render", "resolve"]


def __getattr__(name: str) -> object:
    if name in ("TARGETS", "render", "resolve"):
        from dtcc.emit import targets

        return getattr(targets, name)
    raise AttributeError(f"module 'dtcc.emit' has no attribute {name!r}")
