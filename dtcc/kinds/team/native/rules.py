"""The numbers and the map of the Battlefield game that the native engine plays.

Everything here was read from magent2 0.3.4 and re-derived, not copied: the agent type of
``battle.get_config`` (hp 10, damage 2, recovery 0.1, kill reward 5, speed 2, view circle 6,
attack circle 1.5), the thesis' reward arguments (``dtcc.tasks.battlefield.BATTLEFIELD_ENV``)
and the walls and starting squares of ``battlefield.generate_map``. The three circles are
magent2's ``CircleRange``: cells of a square kept when their distance from the centre lies
in ``(inner, radius)`` (with a 1e-8 slack), numbered row by row; that numbering *is* the
action numbering (moves 0–12, attacks 13–20), so it is computed, not typed.

Agents are numbered as magent2 numbers them: red (group 0) first, in ``generate_map``'s
order, then blue; a square already taken (a wall) is skipped, as magent2's ``add_agents``
skips it with a warning, so 16 squares per side give 12 agents.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from dtcc.tasks.battlefield import BATTLEFIELD_ENV, MultiAgentTask

__all__ = ["KILL_REWARD", "Layout", "Rules", "battlefield_layout", "circle", "minstd_seed",
           "view_mask"]

KILL_REWARD: Final = 5.0
"""``magent2.environments.battle.battle.KILL_REWARD``."""
MINSTD_M: Final = 2**31 - 1
_LIBRARY_DEFAULTS: Final = {"map_size": 80, "step_reward": -0.005, "dead_penalty": -0.1,
                            "attack_penalty": -0.1, "attack_opponent_reward": 0.2}
"""``battlefield_v5.parallel_env``'s own defaults, for arguments a caller leaves out."""
"""Modulus of libstdc++'s ``minstd_rand0`` (``std::default_random_engine``)."""


def circle(radius: float, inner: float, parity: int) -> tuple[tuple[int, int], ...]:
    """The ``(dx, dy)`` cells of magent2's ``CircleRange(radius, inner, parity)``, in its order.

    Width ``2·int(radius) + parity`` (made odd/even to match ``parity``), centre
    ``int(radius)``; a cell is kept when ``inner - 1e-8 < distance < radius + 1e-8``, where
    the distance is measured from the centre shifted by half a cell for even parity.
    """
    eps = 1e-8
    width = 2 * int(radius + eps) + parity
    if width % 2 != parity:
        width += 1
    centre = int(radius)
    shift = 0.5 if parity == 0 else 0.0
    cells = []
    for i in range(width):
        for j in range(width):
            dist = math.sqrt((j - centre + shift) ** 2 + (i - centre + shift) ** 2)
            if inner - eps < dist < radius + eps:
                cells.append((j - centre, i - centre))
    return tuple(cells)


def view_mask(radius: float) -> NDArray[np.uint8]:
    """``[row, column]`` → 1 if the view circle holds that cell of the square view."""
    side = 2 * int(radius) + 1
    mask = np.zeros((side, side), dtype=np.uint8)
    for dx, dy in circle(radius, 0.0, 1):
        mask[dy + int(radius), dx + int(radius)] = 1
    return mask


@dataclass(frozen=True)
class Rules:
    """One Battlefield game: its map size, time limit, agent type and reward terms.

    The defaults are the thesis' (Table 6.3 and ``BATTLEFIELD_ENV``); magent2 keeps hp,
    damage, recovery and every reward as C ``float``, so the engine does too.
    """

    map_size: int = 80
    """Width and height of the square map (magent2 asks for at least 46)."""
    max_cycles: int = 500
    """Steps until every agent is truncated."""
    hp: float = 10.0
    """Full hp (observations show hp / full)."""
    damage: float = 2.0
    """Hp one attack takes; an agent dies when its hp drops below 0."""
    step_recover: float = 0.1
    """Hp every live agent regains after the attacks (capped at full)."""
    kill_supply: float = 0.0
    """Hp a killer gains (magent2's default; Battlefield does not set it)."""
    kill_reward: float = KILL_REWARD
    """Reward of the attack that kills."""
    step_reward: float = -0.005
    """Every agent's reward at the start of each step."""
    dead_penalty: float = -0.1
    """What a dying agent's reward of that step is replaced by."""
    attack_penalty: float = -0.1
    """Added for every attack, hit or miss."""
    attack_opponent_reward: float = 0.9
    """The reward rule: added when an attack hit an opponent without killing it."""
    view_radius: float = 6.0
    """The view circle (13×13 observations)."""
    moves: tuple[tuple[int, int], ...] = field(default_factory=lambda: circle(2.0, 0.0, 1))
    """``(dx, dy)`` of move actions 0–12 (speed 2's circle); ``dy < 0`` is "above"."""
    attacks: tuple[tuple[int, int], ...] = field(
        default_factory=lambda: circle(1.5, 0.5, 1))
    """``(dx, dy)`` of attack actions 13–20 (the 8 neighbours)."""

    wrapper_first_step: bool = True
    """Play the PettingZoo wrapper's first step as magent2 0.3.4 does: blue reads red's
    actions (``engine._effective``). False: the game of ``GridWorld`` stepped directly."""

    @classmethod
    def from_env(cls, env: Mapping[str, Any] = BATTLEFIELD_ENV,
                 max_cycles: int = 500) -> Rules:
        """The rules of ``battlefield_v5.parallel_env(**env, max_cycles=...)``.

        Arguments left out take magent2's defaults (attack_opponent_reward 0.2), as the
        environment would; ``minimap_mode`` must be on and ``extra_features`` off.
        """
        if not env.get("minimap_mode", False) or env.get("extra_features", False):
            raise ValueError("the native engine plays minimap_mode=True, extra_features=False")
        got = {**_LIBRARY_DEFAULTS, **env}
        return cls(int(got["map_size"]), max_cycles,
                   step_reward=float(got["step_reward"]),
                   dead_penalty=float(got["dead_penalty"]),
                   attack_penalty=float(got["attack_penalty"]),
                   attack_opponent_reward=float(got["attack_opponent_reward"]))

    def with_moves(self, moves: tuple[tuple[int, int], ...]) -> Rules:
        """The same game with another move table (tests mutate one move with it)."""
        return replace(self, moves=moves)

    def numbers(self) -> NDArray[np.float32]:
        """The float parameters as the engine reads them (``engine.P_*`` order)."""
        return np.array([self.hp, self.damage, self.step_recover, self.kill_supply,
                         self.kill_reward, self.step_reward, self.dead_penalty,
                         self.attack_penalty, self.attack_opponent_reward], dtype=np.float32)


@dataclass(frozen=True)
class Layout:
    """The fixed start of every episode: wall squares and each agent's square and group."""

    walls: tuple[tuple[int, int], ...]
    agents: tuple[tuple[int, int, int], ...]
    """``(x, y, group)`` per agent, in magent2's agent-id order."""

    @property
    def n_agents(self) -> int:
        """Agents of both groups."""
        return len(self.agents)

    def group_size(self, group: int) -> int:
        """Agents that start in ``group``."""
        return sum(1 for a in self.agents if a[2] == group)


def _inner_walls(size: int) -> list[tuple[int, int]]:
    """``generate_map``'s two broken double walls (coordinates truncated like int32)."""
    half = size / 2
    pos: list[tuple[float, float]] = []
    for ys in (range(10, 45), range(50, size // 2 + 25)):
        pos += [(half - c, y) for y in ys for c in (5, 4)]
    for ys in (range(size // 2 - 25, size - 50), range(size - 45, size - 10)):
        pos += [(half + c, y) for y in ys for c in (5, 4)]
    return [(int(x), int(y)) for x, y in pos]


def _square(x0: int, y0: int, side: int) -> list[tuple[int, int]]:
    """Every other square of a ``side``-wide block, x outer, y inner (as magent2 adds)."""
    return [(x, y) for x in range(x0, x0 + side, 2) for y in range(y0, y0 + side, 2)]


def battlefield_layout(size: int = 80) -> Layout:
    """The walls (border included) and the 2 groups of ``generate_map`` on a ``size`` map."""
    border = [(i, 0) for i in range(size)] + [(i, size - 1) for i in range(size)]
    border += [(0, i) for i in range(size)] + [(size - 1, i) for i in range(size)]
    walls = set(border) | set(_inner_walls(size))
    side, gap = int(math.sqrt(20)) * 2, 3
    y0 = (size - side) // 2
    starts = (_square(size // 2 - gap - side, y0, side), _square(size // 2 + gap, y0, side))
    taken = set(walls)
    agents = []
    for group, squares in enumerate(starts):
        for x, y in squares:
            if (x, y) not in taken:
                taken.add((x, y))
                agents.append((x, y, group))
    return Layout(tuple(sorted(walls)), tuple(agents))


def minstd_seed(seed: int) -> int:
    """The ``minstd_rand0`` state after magent2's ``set_seed(seed)``.

    The seed goes through a C ``int`` (``ctypes.c_int``) and then ``unsigned long`` (sign
    extended), is reduced modulo 2³¹−1, and a zero state becomes 1 (libstdc++'s rule).
    """
    s32 = (int(seed) + 2**31) % 2**32 - 2**31
    state = (s32 % 2**64) % MINSTD_M
    return state if state != 0 else 1


def native_supported(task: MultiAgentTask) -> bool:
    """True for Battlefield with the thesis' arguments (the game the native engine plays)."""
    return (task.id == "battlefield" and task.features == "battlefield"
            and dict(task.env) == dict(BATTLEFIELD_ENV))
