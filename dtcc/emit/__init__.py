"""Emitters: a policy to dependency-free Python, C99, and a Markdown rule sheet.

``render(policy, target, name)`` returns the files as text; ``dtcc compile`` writes them.
The emitters read only the IR and the policy file's model; nothing below imports them.
"""

from dtcc.emit.common import resolve
from dtcc.emit.targets import TARGETS, render

__all__ = ["TARGETS", "render", "resolve"]
