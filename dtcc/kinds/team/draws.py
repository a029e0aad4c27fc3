"""An episode's random draws, made as the episode reaches them.

An episode's stream is fixed (``run_episode``'s order): an exploration uniform per team
agent for every step up to the time limit, then a random action per team agent for every
step, then an action per opponent for every step. Drawing the three blocks up front made
memory grow with ``max_cycles`` (one typo asked for gigabytes); here each block is drawn
:data:`CHUNK` steps at a time from a copy of the generator placed at the block's start.
That gives the same numbers as one call: numpy's ``random`` takes one 64-bit word per
double, and ``integers`` keeps a half-used word in the bit generator's state, so a block
drawn in pieces is the block drawn at once, and the generator ends where it would have
(``tests/kinds/team/test_draws.py`` proves it on the real generator).
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from dtcc.tasks.battlefield import MultiAgentTask

__all__ = ["CHUNK", "Block", "EpisodeDraws"]

CHUNK: Final = 512
"""Steps of draws held at once: an episode of the thesis' 500 steps draws each block once."""

Draw = Callable[[np.random.Generator, int], NDArray[Any]]
"""``draw(rng, n)``: the next ``n`` rows of a block."""


class Block:
    """One block of ``rows`` rows; ``rows`` holds rows ``start`` to ``start + len(rows)``.

    Building it moves ``rng`` past the whole block (drawn and dropped a chunk at a time), as
    one up-front call would have; the later chunks come from a copy kept at their start.
    """

    def __init__(self, rng: np.random.Generator, rows: int, draw: Draw) -> None:
        first = min(rows, CHUNK)
        self.rows: NDArray[Any] = draw(rng, first)
        self.start = 0
        self._left = rows - first
        self._draw = draw
        self._rest = copy.deepcopy(rng) if self._left else None
        for done in range(first, rows, CHUNK):
            draw(rng, min(CHUNK, rows - done))

    def advance(self) -> None:
        """Hold the next chunk (the episode has used every row of this one)."""
        if self._rest is None or self._left <= 0:
            raise IndexError("the episode ran past its block of draws")
        n = min(CHUNK, self._left)
        self.start += len(self.rows)
        self.rows = self._draw(self._rest, n)
        self._left -= n


@dataclass(frozen=True, slots=True)
class EpisodeDraws:
    """The three blocks of one episode, advanced together (they share ``start``)."""

    explore: Block
    wander: Block
    foes: Block

    @classmethod
    def of(cls, rng: np.random.Generator, task: MultiAgentTask) -> EpisodeDraws:
        """The episode's draws from ``rng``, which ends past all of them."""
        rows, team, foes = task.max_cycles + 1, len(task.team), len(task.opponents)
        n_actions, n_foe_actions = task.n_actions, task.n_foe_actions
        return cls(Block(rng, rows, lambda g, n: g.random((n, team))),
                   Block(rng, rows, lambda g, n: g.integers(n_actions, size=(n, team))),
                   Block(rng, rows, lambda g, n: g.integers(n_foe_actions, size=(n, foes))))

    @property
    def start(self) -> int:
        """The step of the rows held."""
        return self.explore.start

    @property
    def stop(self) -> int:
        """The first step past the rows held."""
        return self.explore.start + len(self.explore.rows)

    def advance(self) -> None:
        """Hold the next chunk of every block."""
        for block in (self.explore, self.wander, self.foes):
            block.advance()
