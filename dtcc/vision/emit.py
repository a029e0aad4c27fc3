"""``dtcc compile`` of a pipeline: python, c or markdown (the rule sheet)."""

from __future__ import annotations

from dtcc.errors import DtccError
from dtcc.policy import Policy
from dtcc.vision.emit_code import emit_c, emit_python

__all__ = ["TARGETS", "render"]

TARGETS = ("python", "c", "markdown")


def render(policy: Policy, target: str, name: str = "policy") -> dict[str, str]:
    """File name -> text of the pipeline for ``target``."""
    if target == "python":
        return emit_python(policy, name)
    if target == "c":
        return emit_c(policy, name)
    if target == "markdown":
        from dtcc.vision.sheet import emit_sheet

        return emit_sheet(policy, name)
    raise DtccError("--target", f"unknown target {target!r} (known: {', '.join(TARGETS)})")
