"""magent2's Battlefield game on arrays, in numba: reset, step, observations and features.

One :func:`step` is magent2's ``set_action`` (both groups) + ``GridWorld::step`` in its
order (``src/gridworld/GridWorld.cc``): the attack buffer (red's attackers then blue's, in
agent order) is shuffled by Fisher–Yates with ``j = minstd_rand0() % (i + 1)``; attacks
resolve in that order (dead attackers skipped; a blank square, a wall or a teammate costs
only the attack penalty; a hit takes ``damage``, and hp below 0 kills: the victim leaves the
map and its reward of the step *becomes* the dead penalty, the killer earns the kill
reward); every live agent recovers hp; moves follow in agent order, each a jump to its
target square that happens only if that square is free (no path check; a 2-square move
over a wall is allowed); then the reward rule pays ``attack_opponent_reward`` to every
agent whose attack hit without killing, and the game is over once a group has no live
agent. Everything that magent2 keeps as C ``float`` (hp, rewards) is float32 here, with the
same operations in the same order, so the numbers are the same bits.

State between calls is plain arrays (see :func:`new_state`); magent2's ``clear_dead`` (drop
the dead, reset rewards to the step reward) runs at the start of the next step, so after a
step the arrays hold exactly what magent2 holds when the PettingZoo wrapper reads
observations, rewards and alive flags: the agents that died in that step still count in the
minimaps. :class:`Engine` wraps the arrays for Python callers and the lockstep test.
"""

from __future__ import annotations

from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from dtcc.jit import njit
from dtcc.kinds.team.native.rules import (
    MINSTD_M,
    Layout,
    Rules,
    battlefield_layout,
    minstd_seed,
    view_mask,
)
from dtcc.tasks.battlefield_features import BIN, N_FEATURES

__all__ = ["Engine", "agent_features", "features_many", "minimaps", "minstd_next",
           "minstd_state", "new_state", "observe", "observe_many", "reset", "step"]

# columns of the int64 agent table
X, Y, GROUP, DEAD, LISTED, OP, OBJ = range(7)
# magent2's EventOp values that matter here (OP_NULL 0 otherwise)
OP_ATTACK, OP_KILL, OP_COLLIDE = 1, 2, 3
# the float32 parameters (Rules.numbers)
P_HP, P_DAMAGE, P_RECOVER, P_SUPPLY, P_KILL, P_STEP, P_DEAD, P_ATTACK, P_OPPONENT = range(9)
# misc int64 slots: minstd state, frames played, game over, the wrapper's first-step quirk
M_RNG, M_FRAMES, M_DONE, M_QUIRK = range(4)
WALL: Final = -2
EMPTY: Final = -1
_M: Final = MINSTD_M
_A: Final = 16807
_CELLS_R = np.array([4, 6, 6, 8, 5, 5, 5, 6, 6, 7, 7, 7], dtype=np.int64)
_CELLS_C = np.array([6, 4, 8, 6, 5, 6, 7, 5, 7, 5, 6, 7], dtype=np.int64)
"""View cells of features 0–11 (two squares above, left, right, below; the 8 neighbours)."""


@njit(cache=True)
def reset(cell: Any, ag: Any, hp: Any, reward: Any, misc: Any, start_cell: Any,
          start: Any, numbers: Any, rng_state: int, quirk: int) -> None:
    """The state of ``env.reset(seed=...)``: walls, agents at their squares, full hp.

    ``quirk`` 1 plays the PettingZoo wrapper's first step (:func:`_effective`).
    """
    cell[:] = start_cell
    for i in range(start.shape[0]):
        ag[i, X], ag[i, Y], ag[i, GROUP] = start[i, 0], start[i, 1], start[i, 2]
        ag[i, DEAD], ag[i, LISTED], ag[i, OP], ag[i, OBJ] = 0, 1, 0, -1
        cell[start[i, 1], start[i, 0]] = i
        hp[i] = numbers[P_HP]
        reward[i] = numbers[P_STEP]
    misc[M_RNG], misc[M_FRAMES], misc[M_DONE], misc[M_QUIRK] = rng_state, 0, 0, quirk


@njit(cache=True)
def minstd_state(seed: int) -> int:
    """``minstd_seed`` for a seed in ``[0, 2**31)`` (the episode seeds), inside numba."""
    state = seed % _M
    return state if state != 0 else 1


@njit(cache=True)
def _clear_dead(ag: Any, reward: Any, numbers: Any) -> None:
    """magent2's ``clear_dead``: the dead leave the groups, the others start a new step."""
    for i in range(ag.shape[0]):
        if ag[i, LISTED] == 0:
            continue
        if ag[i, DEAD] != 0:
            ag[i, LISTED] = 0
        else:
            reward[i] = numbers[P_STEP]
            ag[i, OP], ag[i, OBJ] = 0, -1


@njit(cache=True)
def minstd_next(x: int) -> int:
    """The next state (and output) of ``minstd_rand0``: ``16807·x mod (2³¹ − 1)``."""
    return (x * _A) % _M


@njit(cache=True)
def _shuffle(order: Any, n: int, misc: Any) -> None:
    """``GridWorld::step``'s shuffle: ``j = minstd_rand0() % (i + 1)``, swap, for each i."""
    x = misc[M_RNG]
    for i in range(n):
        x = minstd_next(x)
        j = x % (i + 1)
        order[i], order[j] = order[j], order[i]
    misc[M_RNG] = x


@njit(cache=True)
def _attack(i: int, k: int, cell: Any, ag: Any, hp: Any, reward: Any, numbers: Any,
            attacks: Any) -> None:
    """Agent ``i`` attacks its ``k``-th neighbour (``Map::get_attack_obj``, ``do_attack``)."""
    tx, ty = ag[i, X] + attacks[k, 0], ag[i, Y] + attacks[k, 1]
    target = EMPTY
    if 0 <= tx < cell.shape[1] and 0 <= ty < cell.shape[0]:
        o = cell[ty, tx]
        if o >= 0 and ag[o, GROUP] != ag[i, GROUP]:
            target = o
    if target < 0:
        reward[i] = reward[i] + numbers[P_ATTACK]
        return
    gain = numbers[P_KILL] * np.float32(0.0)
    hp[target] = hp[target] - numbers[P_DAMAGE]
    if hp[target] < np.float32(0.0):
        ag[target, DEAD] = 1
        reward[target] = numbers[P_DEAD]
        cell[ty, tx] = EMPTY
        ag[i, OP], ag[i, OBJ] = OP_KILL, target
        healed = hp[i] + numbers[P_SUPPLY]
        hp[i] = healed if healed < numbers[P_HP] else numbers[P_HP]
        gain = numbers[P_KILL]
    else:
        ag[i, OP], ag[i, OBJ] = OP_ATTACK, target
    reward[i] = reward[i] + (gain + numbers[P_ATTACK])


@njit(cache=True)
def _move(i: int, k: int, cell: Any, ag: Any, moves: Any) -> None:
    """``Map::do_move``: jump to the target square if it is inside, not a wall, not taken."""
    nx, ny = ag[i, X] + moves[k, 0], ag[i, Y] + moves[k, 1]
    if nx < 0 or ny < 0 or nx + 1 >= cell.shape[1] or ny + 1 >= cell.shape[0]:
        return
    o = cell[ny, nx]
    if o == EMPTY or o == i:
        cell[ag[i, Y], ag[i, X]] = EMPTY
        cell[ny, nx] = i
        ag[i, X], ag[i, Y] = nx, ny
    elif o >= 0:
        ag[i, OP], ag[i, OBJ] = OP_COLLIDE, o


@njit(cache=True)
def _effective(ag: Any, misc: Any, actions: Any, acts: Any) -> None:
    """The actions magent2 applies: ``actions``, except at the first step of an episode.

    magent2 0.3.4's PettingZoo ``reset`` counts the groups (``team_sizes``) after
    ``GridWorld.reset`` empties them and before ``generate_map`` fills them, so at the first
    step it hands each group an empty slice of the action array, all starting at its first
    element, and ``set_action`` reads one action per agent from there: group 1's k-th agent
    plays ``actions[k]`` — blue plays red's first actions. From the second step the sizes are
    right. ``misc[M_QUIRK] = 0`` turns this off (the game as ``GridWorld`` alone plays it).
    """
    k = 0
    first = misc[M_FRAMES] == 0 and misc[M_QUIRK] != 0
    for i in range(ag.shape[0]):
        if first and ag[i, GROUP] == 1:
            acts[i] = actions[k]
            k += 1
        else:
            acts[i] = actions[i]


@njit(cache=True)
def step(cell: Any, ag: Any, hp: Any, reward: Any, misc: Any, numbers: Any, moves: Any,
         attacks: Any, actions: Any, order: Any, acts: Any) -> bool:
    """One game step from each listed agent's action (``actions[i]``); True: game over.

    ``order`` and ``acts`` are scratch space of one int per agent (the attack buffer, the
    actions the groups actually read: see :func:`_effective`).
    """
    _clear_dead(ag, reward, numbers)
    n_moves, n = moves.shape[0], ag.shape[0]
    _effective(ag, misc, actions, acts)
    n_attacks = 0
    for i in range(n):
        if ag[i, LISTED] != 0 and acts[i] >= n_moves:
            order[n_attacks] = i
            n_attacks += 1
    _shuffle(order, n_attacks, misc)
    for t in range(n_attacks):
        i = order[t]
        if ag[i, DEAD] == 0:
            _attack(i, acts[i] - n_moves, cell, ag, hp, reward, numbers, attacks)
    for i in range(n):
        if ag[i, LISTED] != 0 and ag[i, DEAD] == 0:
            healed = hp[i] + numbers[P_RECOVER]
            hp[i] = healed if healed < numbers[P_HP] else numbers[P_HP]
    for i in range(n):
        if ag[i, LISTED] != 0 and ag[i, DEAD] == 0 and acts[i] < n_moves:
            _move(i, acts[i], cell, ag, moves)
    alive = np.zeros(2, dtype=np.int64)
    for i in range(n):
        if ag[i, LISTED] != 0:
            if ag[i, OP] == OP_ATTACK:
                reward[i] = reward[i] + numbers[P_OPPONENT]
            if ag[i, DEAD] == 0:
                alive[ag[i, GROUP]] += 1
    misc[M_FRAMES] += 1
    misc[M_DONE] = 1 if alive[0] == 0 or alive[1] == 0 else 0
    return misc[M_DONE] != 0


@njit(cache=True)
def minimaps(ag: Any, size: int, out: Any) -> None:
    """``out[g]``: the 13×13 share of group ``g``'s listed agents per 7×7 bin (float32).

    Listed, not live: magent2 counts the agents that died in this step too (they are cleared
    after the observations), at their last square, and divides by the same count.
    """
    side = out.shape[1]
    scale = (size + side - 1) // side
    out[:] = 0
    total = np.zeros(2, dtype=np.int64)
    for i in range(ag.shape[0]):
        if ag[i, LISTED] != 0:
            g = ag[i, GROUP]
            out[g, ag[i, Y] // scale, ag[i, X] // scale] += np.float32(1.0)
            total[g] += 1
    for g in range(2):
        if total[g] > 0:
            for r in range(side):
                for c in range(side):
                    out[g, r, c] = out[g, r, c] / np.float32(total[g])


@njit(cache=True)
def observe(cell: Any, ag: Any, hp: Any, numbers: Any, mask: Any, maps: Any, a: int,
            out: Any) -> None:
    """Agent ``a``'s raw observation ``(13, 13, 9)`` exactly as magent2's minimap mode gives it.

    ``maps`` is :func:`minimaps` of this step. Channels: wall; own team presence, hp/full,
    minimap; other team's three; x/width and y/height. Cells off the map or outside the view
    circle are zeros; each minimap has +1 at the agent's own bin.
    """
    out[:] = 0
    half = mask.shape[0] // 2
    size_y, size_x = cell.shape[0], cell.shape[1]
    g = ag[a, GROUP]
    for r in range(mask.shape[0]):
        for c in range(mask.shape[1]):
            x, y = ag[a, X] + c - half, ag[a, Y] + r - half
            if mask[r, c] == 0 or x < 0 or y < 0 or x >= size_x or y >= size_y:
                continue
            o = cell[y, x]
            if o == WALL:
                out[r, c, 0] = 1.0
            elif o >= 0:
                ch = 1 if ag[o, GROUP] == g else 4
                out[r, c, ch] = 1.0
                out[r, c, ch + 1] = hp[o] / numbers[P_HP]
    scale = (size_x + mask.shape[0] - 1) // mask.shape[0]
    sx, sy = ag[a, X] // scale, ag[a, Y] // scale
    for j in range(2):
        ch = 3 if j == g else 6
        out[:, :, ch] = maps[j]
        out[sy, sx, ch] = maps[j, sy, sx] + np.float32(1.0)
    out[:, :, 7] = np.float32(ag[a, X]) / np.float32(size_x)
    out[:, :, 8] = np.float32(ag[a, Y]) / np.float32(size_y)


@njit(cache=True)
def _own_bin(coordinate: int, size: int, width: float) -> int:
    """The feature stage's own-bin rule on the observation's float32 coordinate."""
    value = np.float64(np.float32(coordinate) / np.float32(size))
    return min(max(int(value / width + 1e-4), 0), 12)


@njit(cache=True)
def _density(maps: Any, j: int, sx: int, sy: int, own: float, bx: int, by: int, out: Any,
             at: int) -> None:
    """Above, left, same, right, below of one minimap as the agent sees it (+1 at its bin)."""
    above = left = right = below = 0.0
    side = maps.shape[1]
    for r in range(side):
        for c in range(side):
            v32 = maps[j, r, c]
            if r == sy and c == sx:
                v32 = v32 + np.float32(1.0)
            v = np.float64(v32)
            if r < by:
                above += v
            elif r > by:
                below += v
            if c < bx:
                left += v
            elif c > bx:
                right += v
    same = maps[j, by, bx]
    if by == sy and bx == sx:
        same = same + np.float32(1.0)
    out[at], out[at + 1], out[at + 3], out[at + 4] = above, left, right, below
    out[at + 2] = max(np.float64(same) - own, 0.0)


@njit(cache=True)
def _near(cell: Any, ag: Any, hp: Any, a: int, r: int, c: int, half: int) -> int:
    """What view cell ``(r, c)`` of agent ``a`` shows: 0 nothing, 1 obstacle, 2 enemy."""
    x, y = ag[a, X] + c - half, ag[a, Y] + r - half
    if x < 0 or y < 0 or x >= cell.shape[1] or y >= cell.shape[0]:
        return 0
    o = cell[y, x]
    if o == WALL:
        return 1
    if o < 0 or hp[o] <= np.float32(0.0):
        return 0
    return 1 if ag[o, GROUP] == ag[a, GROUP] else 2


@njit(cache=True)
def agent_features(cell: Any, ag: Any, hp: Any, mask: Any, maps: Any, a: int, allies: int,
                   enemies: int, width: float, out: Any) -> None:
    """Agent ``a``'s 34 features straight from the state, equal to the feature stage's.

    The same doubles as ``dtcc.tasks.battlefield_kernel.features_into`` on :func:`observe`'s
    observation (the tests check it bit for bit), without writing the observation: the
    minimap cells are the same float32 values summed in the same order, the local counts
    are the live enemies inside the view circle. ``width`` is the feature stage's ``BIN``.
    """
    half = mask.shape[0] // 2
    for k in range(12):
        out[k] = 1.0 if _near(cell, ag, hp, a, _CELLS_R[k], _CELLS_C[k], half) == 1 else 0.0
    size = cell.shape[1]
    scale = (size + mask.shape[0] - 1) // mask.shape[0]
    sx, sy = ag[a, X] // scale, ag[a, Y] // scale
    bx, by = _own_bin(ag[a, X], size, width), _own_bin(ag[a, Y], cell.shape[0], width)
    g = ag[a, GROUP]
    mates = max(np.float64(allies), 1.0)
    _density(maps, g, sx, sy, 1.0 + 1.0 / mates, bx, by, out, 12)
    _density(maps, 1 - g, sx, sy, 1.0, bx, by, out, 17)
    up = lt = rt = dn = 0
    for o in range(ag.shape[0]):
        if ag[o, LISTED] == 0 or ag[o, DEAD] != 0 or ag[o, GROUP] == g:
            continue
        dc, dr = ag[o, X] - ag[a, X], ag[o, Y] - ag[a, Y]
        if -half <= dr <= half and -half <= dc <= half and mask[dr + half, dc + half] != 0 \
                and hp[o] > np.float32(0.0):
            up += dr < 0
            dn += dr > 0
            lt += dc < 0
            rt += dc > 0
    divisor = max(np.float64(enemies), 1.0)
    out[22], out[23], out[24], out[25] = up / divisor, lt / divisor, rt / divisor, dn / divisor
    for k in range(8):
        seen = _near(cell, ag, hp, a, _CELLS_R[k + 4], _CELLS_C[k + 4], half)
        out[26 + k] = 1.0 if seen == 2 else 0.0


@njit(cache=True)
def observe_many(cell: Any, ag: Any, hp: Any, numbers: Any, mask: Any, maps: Any,
                 agents: Any, out: Any) -> None:
    """:func:`observe` for ``agents[k]`` into ``out[k]``, the minimaps made once."""
    minimaps(ag, cell.shape[1], maps)
    for k in range(agents.shape[0]):
        observe(cell, ag, hp, numbers, mask, maps, agents[k], out[k])


@njit(cache=True)
def features_many(cell: Any, ag: Any, hp: Any, mask: Any, maps: Any, agents: Any,
                  allies: int, enemies: int, width: float, out: Any) -> None:
    """:func:`agent_features` for ``agents[k]`` into ``out[k]``, the minimaps made once."""
    minimaps(ag, cell.shape[1], maps)
    for k in range(agents.shape[0]):
        agent_features(cell, ag, hp, mask, maps, agents[k], allies, enemies, width, out[k])


Ints = NDArray[np.int64]


def new_state(rules: Rules, layout: Layout) -> dict[str, NDArray[Any]]:
    """Fresh arrays for one game (the engine's whole state, plus its fixed tables)."""
    size, n = rules.map_size, layout.n_agents
    start_cell = np.full((size, size), EMPTY, dtype=np.int64)
    for x, y in layout.walls:
        start_cell[y, x] = WALL
    return {"cell": start_cell.copy(), "start_cell": start_cell,
            "ag": np.zeros((n, 7), dtype=np.int64), "hp": np.zeros(n, dtype=np.float32),
            "reward": np.zeros(n, dtype=np.float32), "misc": np.zeros(4, dtype=np.int64),
            "start": np.array(layout.agents, dtype=np.int64).reshape(n, 3),
            "numbers": rules.numbers(), "moves": np.array(rules.moves, dtype=np.int64),
            "attacks": np.array(rules.attacks, dtype=np.int64),
            "mask": view_mask(rules.view_radius), "order": np.zeros(n, dtype=np.int64),
            "acts": np.zeros(n, dtype=np.int64),
            "maps": np.zeros((2, 13, 13), dtype=np.float32)}


class Engine:
    """One native Battlefield game for Python callers: reset, step, read, observe."""

    def __init__(self, rules: Rules | None = None) -> None:
        self.rules = rules or Rules()
        self.layout = battlefield_layout(self.rules.map_size)
        self.s = new_state(self.rules, self.layout)
        self.done = False

    def reset(self, seed: int) -> None:
        """``env.reset(seed=seed)``."""
        s = self.s
        reset(s["cell"], s["ag"], s["hp"], s["reward"], s["misc"], s["start_cell"],
              s["start"], s["numbers"], minstd_seed(seed), int(self.rules.wrapper_first_step))
        self.done = False

    def step(self, actions: NDArray[np.integer]) -> bool:
        """One step; ``actions[i]`` for agent ``i`` (ignored for agents gone); True: over."""
        s = self.s
        self.done = bool(step(s["cell"], s["ag"], s["hp"], s["reward"], s["misc"],
                              s["numbers"], s["moves"], s["attacks"],
                              np.asarray(actions, dtype=np.int64), s["order"], s["acts"]))
        return self.done

    @property
    def listed(self) -> NDArray[np.bool_]:
        """Agents magent2 still lists (alive before this step): those the wrapper reports."""
        return self.s["ag"][:, LISTED] != 0

    @property
    def alive(self) -> NDArray[np.bool_]:
        """Agents alive after this step."""
        ag = self.s["ag"]
        return (ag[:, LISTED] != 0) & (ag[:, DEAD] == 0)

    @property
    def positions(self) -> Ints:
        """``(n, 2)`` x, y of every agent (a dead agent's last square)."""
        return self.s["ag"][:, [X, Y]].copy()

    @property
    def truncated(self) -> bool:
        """The wrapper's time limit: ``frames >= max_cycles``."""
        return int(self.s["misc"][M_FRAMES]) >= self.rules.max_cycles

    def rewards(self) -> NDArray[np.float32]:
        """This step's reward of every agent (meaningful for listed agents)."""
        return self.s["reward"].copy()

    def terminated(self) -> NDArray[np.bool_]:
        """The wrapper's terminations of listed agents: all if the game is over, else dead."""
        if self.done:
            return self.listed.copy()
        return self.listed & (self.s["ag"][:, DEAD] != 0)

    def observations(self, agents: NDArray[np.integer]) -> NDArray[np.float32]:
        """``(len(agents), 13, 13, 9)`` raw observations of the given agents."""
        s, ids = self.s, np.asarray(agents, dtype=np.int64)
        out = np.zeros((len(ids), 13, 13, 9), dtype=np.float32)
        observe_many(s["cell"], s["ag"], s["hp"], s["numbers"], s["mask"], s["maps"], ids, out)
        return out

    def features(self, agents: NDArray[np.integer], allies: int,
                 enemies: int) -> NDArray[np.float64]:
        """``(len(agents), 34)`` features of the given agents with the two live counts."""
        s, ids = self.s, np.asarray(agents, dtype=np.int64)
        out = np.zeros((len(ids), N_FEATURES), dtype=np.float64)
        features_many(s["cell"], s["ag"], s["hp"], s["mask"], s["maps"], ids, allies, enemies,
                      BIN, out)
        return out
