"""The native Battlefield backend of team runs: magent2's game re-implemented in numba.

``rules`` holds the game's numbers and the map (plain Python, read from magent2 0.3.4's
C++ and Python, see ``specs/battlefield.md``); ``engine`` plays the game on arrays, bit for
bit as magent2 does (``tests/kinds/team/test_native_engine.py`` replays both in lockstep).
"""

from __future__ import annotations

__all__: list[str] = []
