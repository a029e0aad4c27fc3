"""Locate shipped data (grammars, templates) whether dtcc is installed or run from a checkout.

The design card keeps ``grammars/`` and ``templates/`` at the repository's top level; the
build maps them into the package as ``dtcc.data.grammars`` and ``dtcc.data.templates`` so a
plain ``pip install .`` carries them.
"""

from __future__ import annotations

from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

__all__ = ["grammar_path", "grammars_dir", "templates_dir"]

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
