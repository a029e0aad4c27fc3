"""Emitters: any artefact to dependency-free Python, C99, and a Markdown rule sheet.

``render(subject, target, name)`` returns the files as text (a policy, a vision pipeline,
a team); ``dtcc compile`` writes them. The emitters read only the IR, the policy file's
model and the registered feature stages; nothing below imports them, and they import no
run kind (a team hands them its ``deployment()``).
"""

from dtcc.emit.common import resolve
from dtcc.emit.deploy import Deployable, Deployment, Member
from dtcc.emit.targets import TARGETS, render

__all__ = ["TARGETS", "Deployable", "Deployment", "Member", "render", "resolve"]
