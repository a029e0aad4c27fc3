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
           "minstd_state", "new_state", "occupants", "observe", "observe_many", "reset", "step"]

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
_CELLS_R = np.array([4, 6, 6, 8, 5, 5, 5, 6, 6, 7, 7, 7, 5, 5, 5, 6, 6, 7, 7, 7], dtype=np.int64)
_CELLS_C = np.array([6, 4, 8, 6, 5, 6, 7, 5, 7, 5, 6, 7, 5, 6, 7, 5, 7, 5, 6, 7], dtype=np.int64)
"""View cells of features 0–11 (obstacle two squares above, left, right, below; in the 8
neighbours), then of features 26–33 (enemy in the 8 neighbours)."""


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


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def minstd_next(x: int) -> int:
    """The next state (and output) of ``minstd_rand0``: ``16807·x mod (2³¹ − 1)``."""
    return (x * _A) % _M


@njit(cache=True, inline="always")
def _shuffle(order: Any, n: int, misc: Any) -> None:
    """``GridWorld::step``'s shuffle: ``j = minstd_rand0() % (i + 1)``, swap, for each i."""
    x = misc[M_RNG]
    for i in range(n):
        x = minstd_next(x)
        j = x % (i + 1)
        order[i], order[j] = order[j], order[i]
    misc[M_RNG] = x


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def minimaps(ag: Any, size: int, out: Any, counts: Any, sums: Any) -> None:
    """``out[g]``: the 13×13 share of group ``g``'s listed agents per 7×7 bin (float32).

    Listed, not live: magent2 counts the agents that died in this step too (they are cleared
    after the observations), at their last square, and divides by the same count: float32
    count / float32 total, as its ``minimap.at(..) /= total_ct``. Also ``sums[g, 0, k]``,
    the map's cells in rows ``< k`` and ``sums[g, 1, k]`` in columns ``< k``, as doubles:
    every such sum is exact (the cells are multiples of 2⁻²⁷ below 2, see
    ``dtcc.tasks.battlefield_features._densities``), so a half-plane is a difference of two
    prefixes and equals the feature stage's cell-by-cell sum bit for bit. Only the bins
    that hold agents are touched; ``counts`` is int scratch of ``out``'s shape.
    """
    side = out.shape[1]
    scale = (size + side - 1) // side
    out[:] = 0
    counts[:] = 0
    sums[:] = 0.0
    total0 = total1 = 0
    for i in range(ag.shape[0]):
        if ag[i, LISTED] != 0:
            counts[ag[i, GROUP], ag[i, Y] // scale, ag[i, X] // scale] += 1
            if ag[i, GROUP] == 0:
                total0 += 1
            else:
                total1 += 1
    for i in range(ag.shape[0]):
        g, r, c = ag[i, GROUP], ag[i, Y] // scale, ag[i, X] // scale
        if ag[i, LISTED] == 0 or counts[g, r, c] == 0:
            continue
        total = total0 if g == 0 else total1
        value = np.float32(counts[g, r, c]) / np.float32(total)
        out[g, r, c] = value
        counts[g, r, c] = 0
        sums[g, 0, r + 1] += np.float64(value)
        sums[g, 1, c + 1] += np.float64(value)
    for g in range(2):
        for k in range(side):
            sums[g, 0, k + 1] += sums[g, 0, k]
            sums[g, 1, k + 1] += sums[g, 1, k]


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


@njit(cache=True, inline="always")
def _own_bin(coordinate: int, size: int, width: float) -> int:
    """The feature stage's own-bin rule on the observation's float32 coordinate."""
    value = np.float64(np.float32(coordinate) / np.float32(size))
    return min(max(int(value / width + 1e-4), 0), 12)


@njit(cache=True, inline="always")
def _density(maps: Any, sums: Any, j: int, sx: int, sy: int, own: float, bx: int, by: int,
             out: Any, at: int) -> None:
    """Above, left, same, right, below of minimap ``j`` as the agent sees it (+1 at its bin).

    The agent's +1 marker is the float32 sum magent2 writes; it enters a half-plane as the
    exact difference it makes to that cell.
    """
    side = maps.shape[1]
    base = maps[j, sy, sx]
    marked = base + np.float32(1.0)
    delta = np.float64(marked) - np.float64(base)
    rows, cols = sums[j, 0], sums[j, 1]
    above, below = rows[by], rows[side] - rows[by + 1]
    left, right = cols[bx], cols[side] - cols[bx + 1]
    if sy < by:
        above += delta
    elif sy > by:
        below += delta
    if sx < bx:
        left += delta
    elif sx > bx:
        right += delta
    same = marked if by == sy and bx == sx else maps[j, by, bx]
    out[at], out[at + 1], out[at + 3], out[at + 4] = above, left, right, below
    out[at + 2] = max(np.float64(same) - own, 0.0)


@njit(cache=True, inline="always")
def occupants(ag: Any, hp: Any, numbers: Any, out: Any) -> None:
    """``out[v + 2]``: what a square holding ``cell`` value ``v`` shows in the view.

    2 a wall, 3 nothing, else the group of the agent there, if its hp channel
    (hp / full) is above 0 as the feature stage asks (3 otherwise). One table a step makes
    each agent's 20 neighbour reads branch-free lookups.
    """
    out[0], out[1] = 2, 3
    for o in range(ag.shape[0]):
        seen = ag[o, LISTED] != 0 and ag[o, DEAD] == 0 and hp[o] / numbers[P_HP] > 0
        out[o + 2] = ag[o, GROUP] if seen else 3


@njit(cache=True, inline="always")
def _near(cell: Any, occ: Any, ax: int, ay: int, r: int, c: int) -> int:
    """The :func:`occupants` class of view cell ``(r, c)`` (top-left at ``ax, ay``)."""
    x, y = ax + c, ay + r
    if x < 0 or y < 0 or x >= cell.shape[1] or y >= cell.shape[0]:
        return 3
    return occ[cell[y, x] + 2]


@njit(cache=True, inline="always")
def _local(ag: Any, occ: Any, mask: Any, a: int, enemies: int, out: Any) -> None:
    """Features 22–25: live enemies in view rows/columns above, left, right, below."""
    half = mask.shape[0] // 2
    foe = 1 - ag[a, GROUP]
    up = lt = rt = dn = 0
    for o in range(ag.shape[0]):
        if occ[o + 2] != foe:
            continue
        dc, dr = ag[o, X] - ag[a, X], ag[o, Y] - ag[a, Y]
        if -half <= dr <= half and -half <= dc <= half and mask[dr + half, dc + half] != 0:
            up += dr < 0
            dn += dr > 0
            lt += dc < 0
            rt += dc > 0
    divisor = max(np.float64(enemies), 1.0)
    out[22], out[23], out[24], out[25] = up / divisor, lt / divisor, rt / divisor, dn / divisor


@njit(cache=True, inline="always")
def agent_features(cell: Any, ag: Any, occ: Any, mask: Any, maps: Any, sums: Any, a: int,
                   allies: int, enemies: int, width: float, out: Any) -> None:
    """Agent ``a``'s 34 features straight from the state, equal to the feature stage's.

    The same doubles as ``dtcc.tasks.battlefield_kernel.features_into`` on :func:`observe`'s
    observation (the tests check it bit for bit), without writing the observation: the
    minimap cells are the same float32 values, their sums exact (``sums`` is
    :func:`minimaps` of this step), the squares are read through ``occ``
    (:func:`occupants`), the local counts are the live enemies inside the view circle.
    ``width`` is the feature stage's ``BIN``.
    """
    half = mask.shape[0] // 2
    g = ag[a, GROUP]
    ax, ay = ag[a, X] - half, ag[a, Y] - half
    for k in range(20):
        seen = _near(cell, occ, ax, ay, _CELLS_R[k], _CELLS_C[k])
        if k < 12:
            out[k] = 1.0 if seen == 2 or seen == g else 0.0
        else:
            out[k + 14] = 1.0 if seen == 1 - g else 0.0
    size = cell.shape[1]
    scale = (size + mask.shape[0] - 1) // mask.shape[0]
    sx, sy = ag[a, X] // scale, ag[a, Y] // scale
    bx, by = _own_bin(ag[a, X], size, width), _own_bin(ag[a, Y], cell.shape[0], width)
    mates = max(np.float64(allies), 1.0)
    _density(maps, sums, g, sx, sy, 1.0 + 1.0 / mates, bx, by, out, 12)
    _density(maps, sums, 1 - g, sx, sy, 1.0, bx, by, out, 17)
    _local(ag, occ, mask, a, enemies, out)


@njit(cache=True)
def observe_many(cell: Any, ag: Any, hp: Any, numbers: Any, mask: Any, maps: Any,
                 counts: Any, sums: Any, agents: Any, out: Any) -> None:
    """:func:`observe` for ``agents[k]`` into ``out[k]``, the minimaps made once."""
    minimaps(ag, cell.shape[1], maps, counts, sums)
    for k in range(agents.shape[0]):
        observe(cell, ag, hp, numbers, mask, maps, agents[k], out[k])


@njit(cache=True)
def features_many(cell: Any, ag: Any, hp: Any, numbers: Any, mask: Any, maps: Any,
                  counts: Any, sums: Any, occ: Any, agents: Any, allies: int, enemies: int,
                  width: float, out: Any) -> None:
    """:func:`agent_features` for ``agents[k]`` into ``out[k]``, the tables made once."""
    minimaps(ag, cell.shape[1], maps, counts, sums)
    occupants(ag, hp, numbers, occ)
    for k in range(agents.shape[0]):
        agent_features(cell, ag, occ, mask, maps, sums, agents[k], allies, enemies, width,
                       out[k])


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
            "maps": np.zeros((2, 13, 13), dtype=np.float32),
            "sums": np.zeros((2, 2, 14), dtype=np.float64),
            "counts": np.zeros((2, 13, 13), dtype=np.int64),
            "occ": np.zeros(n + 2, dtype=np.int64)}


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
        observe_many(s["cell"], s["ag"], s["hp"], s["numbers"], s["mask"], s["maps"], s["counts"],
                     s["sums"], ids, out)
        return out

    def features(self, agents: NDArray[np.integer], allies: int,
                 enemies: int) -> NDArray[np.float64]:
        """``(len(agents), 34)`` features of the given agents with the two live counts."""
        s, ids = self.s, np.asarray(agents, dtype=np.int64)
        out = np.zeros((len(ids), N_FEATURES), dtype=np.float64)
        features_many(s["cell"], s["ag"], s["hp"], s["numbers"], s["mask"], s["maps"],
                      s["counts"], s["sums"], s["occ"], ids, allies, enemies, BIN, out)
        return out
