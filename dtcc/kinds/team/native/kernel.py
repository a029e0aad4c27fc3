"""A team evaluation in one numba call: engine, features, trees, IQL leaves, red's actions.

This is ``dtcc.kinds.team.episode.run_episode`` line for line over ``n_e`` episodes,
with the environment stepped by ``dtcc.kinds.team.native.engine`` (the same game as
magent2's, proved by the lockstep test), the 34 features computed from its state (bit for
bit the feature stage's), each agent's tree walked from its lowered arrays
(``dtcc.rl.native.lower``) and its leaves learning as ``dtcc.kinds.team.iql.Learner`` does
(same operations, same order). Every uniform an episode uses is drawn by the caller from
the episode's numpy Generator exactly as ``run_episode`` draws it (episode seed, exploration
uniforms, the team's random actions, the opponents' actions), so for one seed both backends
take the same actions and learn the same numbers. The caller holds those draws a chunk of
steps at a time (``dtcc.kinds.team.draws``): the kernel stops at an episode that has used
its rows, keeping the episode's counters and pending transitions in arrays, and the caller
calls it again with the next rows, so memory follows the episodes, not their time limit.

Team agent ``i`` is engine agent ``team_base + i``; opponent ``k`` is engine agent ``k``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dtcc.jit import njit
from dtcc.kinds.team.native.engine import (
    DEAD,
    LISTED,
    agent_features,
    minimaps,
    minstd_state,
    occupants,
    reset,
    step,
)
from dtcc.rl.native.kernel import leaf_of

__all__ = ["team_episodes"]


@njit(cache=True, inline="always")
def _greedy(q: Any, i: int, leaf: int) -> int:
    """The leaf's best action, ties to the lowest index (``Learner.greedy``)."""
    best, arg = q[i, leaf, 0], 0
    for a in range(1, q.shape[2]):
        if q[i, leaf, a] > best:
            best, arg = q[i, leaf, a], a
    return arg


@njit(cache=True, inline="always")
def _update(q: Any, visits: Any, i: int, leaf: int, action: int, reward: float,
            next_leaf: int, discount: float) -> None:
    """``Learner.update``: ``Q += (r + γ max Q(next) − Q) / v``; no next leaf: reward alone."""
    visits[i, leaf, action] += 1
    target = reward
    if next_leaf >= 0:
        best = q[i, next_leaf, 0]
        for a in range(1, q.shape[2]):
            if q[i, next_leaf, a] > best:
                best = q[i, next_leaf, a]
        target = reward + discount * best
    q[i, leaf, action] += (target - q[i, leaf, action]) / visits[i, leaf, action]


@njit(cache=True, inline="always")
def _leaf(k: int, roots: Any, spans: Any, nodes: Any, values: Any, code: Any, consts: Any,
          x: Any, stack: Any) -> int:
    """The leaf id agent ``k``'s lowered tree sends features ``x`` to."""
    n0, n1, c0, c1, k0, k1 = spans[k, 0], spans[k, 1], spans[k, 2], spans[k, 3], \
        spans[k, 4], spans[k, 5]
    return leaf_of(roots[k], nodes[n0:n1], values[n0:n1], code[c0:c1], consts[k0:k1], x, stack)


@njit(cache=True, error_model="numpy")
def team_episodes(s_cell: Any, s_start_cell: Any, s_ag: Any, s_hp: Any, s_reward: Any,
                  s_misc: Any, s_start: Any, s_numbers: Any, s_moves: Any, s_attacks: Any,
                  s_order: Any, s_acts: Any, s_mask: Any, s_maps: Any, s_counts: Any,
                  s_sums: Any, s_occ: Any, roots: Any, spans: Any, nodes: Any, values: Any,
                  code: Any, consts: Any, stack: Any, treed: Any, q: Any, visits: Any,
                  eps: Any, iql: Any, seen: Any, seeds: Any, explore: Any, wander: Any,
                  foes: Any, first: Any, e0: int, carry: Any, pend_leaf: Any, pend_act: Any,
                  pend_rew: Any, learn: bool, quirk: int, max_cycles: int, team_base: int,
                  width: float, returns: Any, kills: Any, completed: Any, steps: Any,
                  agent_steps: Any) -> int:
    """Play episodes ``e0`` on; per-episode figures into the last five arrays.

    ``iql`` is (discount, ε decay, ε floor); ``q``, ``visits``, ``eps`` are the team's leaf
    tables ``[agent, leaf, action]``, updated in place when ``learn``; ``seen[agent, leaf]``
    counts the greedy decisions when not (``Learner.greedy``'s calls). Row ``r`` of episode
    ``e``'s draws is its step ``first[e] + r``. Returns ``len(seeds)`` when every episode is
    played, else the episode that ran out of rows: its step, kills, agent-steps, live allies
    and enemies are in ``carry[:5]``, ``carry[5] = 1`` (continue it, do not reset), its
    pending transitions in ``pend_*``.
    """
    n_team, n_foe = treed.shape[0], team_base
    x = np.zeros(34)
    leaf_now = np.full(n_team, -1, np.int64)
    chosen = np.zeros(n_team, np.int64)
    live = np.zeros(n_team, np.bool_)
    foe_live = np.zeros(n_foe, np.bool_)
    todo = np.zeros(s_ag.shape[0], np.int64)
    discount, decay, floor = iql[0], iql[1], iql[2]
    for e in range(e0, seeds.shape[0]):
        if carry[5] == 0:
            reset(s_cell, s_ag, s_hp, s_reward, s_misc, s_start_cell, s_start, s_numbers,
                  minstd_state(seeds[e]), quirk)
            carry[0], carry[1], carry[2], carry[3], carry[4] = 0, 0, 0, n_team, n_foe
            pend_leaf[:] = -1
            for i in range(n_team):
                returns[e, i] = 0.0
        carry[5] = 0
        t, kill_ct, work, allies, enemies = carry[0], carry[1], carry[2], carry[3], carry[4]
        done = False
        while not done and t < max_cycles:
            row = t - first[e]
            if row >= explore.shape[1]:
                carry[0], carry[1], carry[2], carry[3], carry[4] = t, kill_ct, work, allies, \
                    enemies
                carry[5] = 1
                return e
            any_tree = False
            for i in range(n_team):
                a = team_base + i
                live[i] = s_ag[a, LISTED] != 0 and s_ag[a, DEAD] == 0
                any_tree = any_tree or (live[i] and treed[i])
            if any_tree:
                minimaps(s_ag, s_cell.shape[1], s_maps, s_counts, s_sums)
                occupants(s_ag, s_hp, s_numbers, s_occ)
            for i in range(n_team):
                leaf_now[i] = -1
                if not live[i]:
                    continue
                a = team_base + i
                if treed[i]:
                    agent_features(s_cell, s_ag, s_occ, s_mask, s_maps, s_sums, a, allies,
                                   enemies, width, x)
                    leaf_now[i] = _leaf(i, roots, spans, nodes, values, code, consts, x,
                                        stack)
                leaf = leaf_now[i]
                if leaf < 0:
                    act = wander[e, row, i]
                elif not learn:
                    act = _greedy(q, i, leaf)
                    seen[i, leaf] += 1
                else:
                    if pend_leaf[i] >= 0:
                        _update(q, visits, i, pend_leaf[i], pend_act[i], pend_rew[i], leaf,
                                discount)
                    current = eps[i, leaf]
                    eps[i, leaf] = max(current * decay, floor)
                    act = wander[e, row, i] if explore[e, row, i] < current \
                        else _greedy(q, i, leaf)
                pend_leaf[i] = -1
                chosen[i] = act
                todo[a] = act
            n_live_foes = 0
            for k in range(n_foe):
                foe_live[k] = s_ag[k, LISTED] != 0 and s_ag[k, DEAD] == 0
                if foe_live[k]:
                    todo[k] = foes[e, row, k]
                    n_live_foes += 1
            for i in range(n_team):
                work += live[i]
            work += n_live_foes
            done = step(s_cell, s_ag, s_hp, s_reward, s_misc, s_numbers, s_moves, s_attacks,
                        todo, s_order, s_acts)
            for i in range(n_team):
                if not live[i]:
                    continue
                a = team_base + i
                r = np.float64(s_reward[a])
                returns[e, i] += r
                if done or s_ag[a, DEAD] != 0:
                    allies -= 1
                    if learn and leaf_now[i] >= 0:
                        _update(q, visits, i, leaf_now[i], chosen[i], r, -1, discount)
                elif leaf_now[i] >= 0:
                    pend_leaf[i], pend_act[i], pend_rew[i] = leaf_now[i], chosen[i], r
            for k in range(n_foe):
                if foe_live[k] and (done or s_ag[k, DEAD] != 0):
                    kill_ct += 1
                    enemies -= 1
            t += 1
        if learn:
            _bootstrap(s_cell, s_ag, s_hp, s_numbers, s_mask, s_maps, s_counts, s_sums,
                       s_occ, roots, spans, nodes, values, code, consts, stack, q, visits,
                       pend_leaf, pend_act, pend_rew, allies, enemies, team_base, width,
                       discount, x)
        kills[e], completed[e], steps[e], agent_steps[e] = kill_ct, enemies == 0, t, work
    return seeds.shape[0]


@njit(cache=True)
def _bootstrap(s_cell: Any, s_ag: Any, s_hp: Any, s_numbers: Any, s_mask: Any, s_maps: Any,
               s_counts: Any, s_sums: Any, s_occ: Any, roots: Any, spans: Any, nodes: Any,
               values: Any, code: Any, consts: Any, stack: Any, q: Any, visits: Any,
               pend_leaf: Any, pend_act: Any, pend_rew: Any, allies: int, enemies: int,
               team_base: int, width: float, discount: float, x: Any) -> None:
    """The last transitions of agents alive at the time limit, from the final state."""
    minimaps(s_ag, s_cell.shape[1], s_maps, s_counts, s_sums)
    occupants(s_ag, s_hp, s_numbers, s_occ)
    for i in range(pend_leaf.shape[0]):
        if pend_leaf[i] < 0:
            continue
        agent_features(s_cell, s_ag, s_occ, s_mask, s_maps, s_sums, team_base + i, allies,
                       enemies, width, x)
        leaf = _leaf(i, roots, spans, nodes, values, code, consts, x, stack)
        _update(q, visits, i, pend_leaf[i], pend_act[i], pend_rew[i], leaf, discount)
        pend_leaf[i] = -1
