"""Recognise a team file cheaply, so the commands can dispatch before importing much."""

from __future__ import annotations

from pathlib import Path
from typing import Final

__all__ = ["KEYS", "TEAM_FORMAT", "is_team_file"]

TEAM_FORMAT: Final = "dtcc.team/1"
KEYS: Final = ("kills_mean", "kills_std", "kills_best", "kills_worst", "return_mean",
               "return_std", "return_best", "return_worst", "completed_share", "episodes")
"""Table 6.5's figures of a team test, as ``dtcc test --json`` reports them."""


def is_team_file(path: str | Path) -> bool:
    """Whether a file is (or claims to be) a team file: ``*.team.json`` or its format tag."""
    if str(path).endswith(".team.json"):
        return True
    try:
        with open(path, encoding="utf-8", errors="replace") as handle:
            return f'"{TEAM_FORMAT}"' in handle.read(4096)
    except OSError:
        return False
