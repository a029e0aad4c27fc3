"""How provenance names files: never by an absolute path of the machine that wrote them.

A policy file travels (it is reviewed, shipped, checked into other repositories): an
absolute path such as ``/home/alice/work/g.bnf`` says nothing to a reader elsewhere and
leaks the writer's layout. A path beneath the current directory is recorded relative to
it (``grammars/mine.bnf``, as the user would type it from there); any other is recorded by
its file name alone. The grammar's sha256 beside its name pins the exact text.
"""

from __future__ import annotations

import os
import shlex
from collections.abc import Sequence
from pathlib import Path

__all__ = ["portable_command", "portable_path"]


def portable_path(path: str | os.PathLike[str]) -> str:
    """``path`` relative to the current directory if beneath it, else its file name."""
    given = Path(path)
    if not given.is_absolute():
        return str(given)
    try:
        return str(given.relative_to(Path.cwd()))
    except ValueError:
        pass
    try:
        return str(given.resolve().relative_to(Path.cwd().resolve()))
    except (ValueError, OSError):
        return given.name


def portable_command(args: Sequence[str]) -> str:
    """The ``dtcc ARGS`` command line with every absolute path made :func:`portable_path`."""
    shown = []
    for arg in args:
        option, equals, value = arg.partition("=")
        if arg.startswith("--") and equals:
            shown.append(f"{option}={portable_path(value) if _absolute(value) else value}")
        else:
            shown.append(portable_path(arg) if _absolute(arg) else arg)
    return "dtcc " + shlex.join(shown)


def _absolute(text: str) -> bool:
    return text.startswith("/") or (os.sep != "/" and Path(text).is_absolute())
