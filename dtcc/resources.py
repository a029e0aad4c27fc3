"""Locate shipped data (grammars, templates) whether dtcc is installed or run from a checkout.

The design card keeps ``grammars/`` and ``templates/`` at the repository's top level; the
build maps them into the package as ``dtcc.data.grammars`` and ``dtcc.data.templates`` so a
plain ``pip install .`` carries them.
"""

from __future__ import annotations

from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

__all__ = ["grammar_path", "grammars_dir", "shipped_grammars", "templates_dir"]

_CHECKOUT = Path(__file__).resolve().parent.parent


def _data_dir(name: str) -> Traversable:
    try:
        found = resources.files(f"dtcc.data.{name}")
        if found.is_dir():
            return found
    except ModuleNotFoundError:
        pass
    return _CHECKOUT / name


def grammars_dir() -> Traversable:
    """The directory holding the shipped ``.bnf`` grammars."""
    return _data_dir("grammars")


def templates_dir() -> Traversable:
    """The directory holding the shipped Jinja templates."""
    return _data_dir("templates")


def grammar_path(name: str) -> Path:
    """Path of a shipped grammar by file name (``cartpole_orthogonal.bnf``) or stem."""
    file_name = name if name.endswith(".bnf") else f"{name}.bnf"
    return Path(str(grammars_dir() / file_name))


def shipped_grammars() -> list[tuple[str, str]]:
    """Each shipped grammar's name (file stem) and one line saying what it is, by name.

    The line is the first line of the file's leading ``#`` comment, so the description
    lives next to the rules it describes and cannot drift into a separate index.
    """
    found = []
    for entry in grammars_dir().iterdir():
        if entry.name.endswith(".bnf") and entry.is_file():
            found.append((entry.name.removesuffix(".bnf"), _summary(entry.read_text("utf-8"))))
    return sorted(found)


def _summary(text: str) -> str:
    for line in text.removeprefix("\ufeff").splitlines():
        stripped = line.strip()
        if stripped:
            return stripped.lstrip("#").strip() if stripped.startswith("#") else "(no comment)"
    return "(empty file)"
