"""The native episode loops: tree, ε-greedy leaves, Q-learning and dynamics in one function.

These are ``dtcc.rl.episodes.learning_episode`` and ``greedy_episode`` line for line, with
the environment stepped by ``dtcc.rl.native.envs`` and the uniforms drawn from the episode's
own PCG64 state (``dtcc.rl.native.rng``), so for one seed both paths take the same actions
and learn the same numbers. The kernel runs a *range* of episodes per call: the caller
checks early stopping between ranges with the same Python code as the gymnasium path.

``error_model="numpy"`` makes ``/`` IEEE (numba would raise on a zero divisor, like
Python; dtcc's ``div`` gives ±inf or NaN instead). No ``fastmath``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dtcc.jit import njit
from dtcc.rl.native.envs import reset_state, step
from dtcc.rl.native.rng import next_double, seed_pcg64, stream_seeds

__all__ = ["fsum", "greedy_episodes", "leaf_of", "train_episodes"]


@njit(cache=True, error_model="numpy", inline="always")
def _run_code(code: Any, consts: Any, start: int, end: int, x: Any, stack: Any) -> None:
    """Evaluate one test's bytecode; its two operands end up in ``stack[0]``, ``stack[1]``."""
    top = 0
    for pc in range(start, end):
        op, arg = code[pc, 0], code[pc, 1]
        if op == 0:
            stack[top] = x[arg]
            top += 1
        elif op == 1:
            stack[top] = consts[arg]
            top += 1
        elif op == 6:
            stack[top - 1] = -stack[top - 1]
        elif op == 7:
            stack[top - 1] = math.fabs(stack[top - 1])
        else:
            b, a = stack[top - 1], stack[top - 2]
            top -= 1
            if op == 2:
                stack[top - 1] = a + b
            elif op == 3:
                stack[top - 1] = a - b
            elif op == 4:
                stack[top - 1] = a * b
            elif op == 5:
                stack[top - 1] = a / b
            elif op == 8:
                stack[top - 1] = b if b < a else a
            else:
                stack[top - 1] = b if b > a else a


@njit(cache=True, inline="always")
def _compare(cmp: int, a: float, b: float) -> bool:
    if cmp == 0:
        return a < b
    if cmp == 1:
        return a <= b
    if cmp == 2:
        return a > b
    if cmp == 3:
        return a >= b
    if cmp == 4:
        return a == b
    return a != b


@njit(cache=True, error_model="numpy", inline="always")
def leaf_of(root: int, nodes: Any, values: Any, code: Any, consts: Any, x: Any,
            stack: Any) -> int:
    """The id of the leaf the tree sends input ``x`` to."""
    node = root
    while node >= 0:
        kind = nodes[node, 0]
        if kind == 1:
            a, b = x[nodes[node, 1]], values[node]
        elif kind == 2:  # dot([w...]) <op> c, folded left as dtcc.ir.parse.lower_dot
            start = nodes[node, 3]
            a = consts[start] * x[0]
            for i in range(1, nodes[node, 4] - start):
                a = a + consts[start + i] * x[i]
            b = values[node]
        else:
            _run_code(code, consts, nodes[node, 3], nodes[node, 4], x, stack)
            a, b = stack[0], stack[1]
        node = nodes[node, 5] if _compare(nodes[node, 2], a, b) else nodes[node, 6]
    return ~node


@njit(cache=True, inline="always")
def _features(obs: Any, low: Any, span: Any, x: Any) -> None:
    """The feature stage: identity (no ``low``), or min-max ``(x - low) / span`` per input.

    Element loops, not slice assignment: numba's slice copy checks for overlap and can
    allocate, a cost paid twice per step.
    """
    if low.size:
        for i in range(obs.size):
            x[i] = (obs[i] - low[i]) / span[i]
    else:
        for i in range(obs.size):
            x[i] = obs[i]


@njit(cache=True, inline="always")
def _choose(q: Any, leaf: int, u: float, epsilon: float, random_ties: bool) -> int:
    """ε-greedy by one uniform, as ``dtcc.rl.qlearning.select``, on row ``leaf`` of ``q``.

    Rows are read in place (a row view would cost a reference count per step).
    """
    n = q.shape[1]
    if u < epsilon:
        return min(int(u / epsilon * n), n - 1)
    top, action = q[leaf, 0], 0
    for a in range(1, n):
        if q[leaf, a] > top:
            top, action = q[leaf, a], a
    if not random_ties:
        return action
    count = 0
    for a in range(n):
        if q[leaf, a] == top:
            count += 1
    if count == 1:
        return action
    pick = min(int((u - epsilon) / (1.0 - epsilon) * count), count - 1)
    for a in range(n):
        if q[leaf, a] == top:
            if pick == 0:
                return a
            pick -= 1
    return action


@njit(cache=True, inline="always")
def _row_max(q: Any, leaf: int) -> float:
    """``max(q[leaf])`` as Python computes it (the first of equal maxima)."""
    top = q[leaf, 0]
    for a in range(1, q.shape[1]):
        if q[leaf, a] > top:
            top = q[leaf, a]
    return top


@njit(cache=True, inline="always")
def fsum(values: Any, start: int, end: int, partials: Any) -> float:
    """``math.fsum`` of ``values[start:end]``, for finite values.

    CPython's algorithm: exact partial sums, then one correctly rounded result (so means
    compare exactly as ``statistics.fmean`` does). ``partials`` needs ``end - start`` slots.
    """
    n = 0
    for k in range(start, end):
        x = values[k]
        i = 0
        for j in range(n):
            y = partials[j]
            if math.fabs(x) < math.fabs(y):
                x, y = y, x
            hi = x + y
            lo = y - (hi - x)
            if lo != 0.0:
                partials[i] = lo
                i += 1
            x = hi
        n = i
        if x != 0.0:
            partials[n] = x
            n += 1
    hi, lo = 0.0, 0.0
    if n > 0:
        n -= 1
        hi = partials[n]
        while n > 0:
            x = hi
            n -= 1
            y = partials[n]
            hi = x + y
            lo = y - (hi - x)
            if lo != 0.0:
                break
        if n > 0 and ((lo < 0.0 and partials[n - 1] < 0.0) or
                      (lo > 0.0 and partials[n - 1] > 0.0)):
            y = lo * 2.0
            x = hi + y
            if y == x - hi:
                hi = x
    return hi


@njit(cache=True, inline="always")
def _stalled(returns: Any, count: int, delta: int, partials: Any) -> bool:
    """``EarlyStopping.should_stop`` after ``count`` episodes (means by ``fsum``)."""
    if delta == 0 or count < 2 * delta or count % delta:
        return False
    last = fsum(returns, count - delta, count, partials) / delta
    return last < fsum(returns, count - 2 * delta, count - delta, partials) / delta


@njit(cache=True, inline="always")
def _initial_q(q: Any, low: float, high: float, rng: Any) -> None:
    """``Generator.uniform(low, high, q.shape)``, C order, or the constant ``low``."""
    if low == high:
        q[:] = low
        return
    span = high - low
    for i in range(q.shape[0]):
        for a in range(q.shape[1]):
            q[i, a] = low + span * next_double(rng)


@njit(cache=True, inline="always")
def _start(env: int, seed: Any, k: int, first_obs: Any, work: Any, rng: Any, state: Any,
           obs: Any) -> None:
    """Reset for episode ``k``: state from its seed, observation given or float32(state)."""
    reset_state(env, seed, work, rng, state)
    if first_obs.shape[0]:
        for i in range(obs.size):
            obs[i] = first_obs[k, i]
    else:
        for i in range(obs.size):
            obs[i] = np.float64(np.float32(state[i]))


@njit(cache=True, error_model="numpy")
def train_episodes(env: int, max_steps: int, n_episodes: int, train_entropy: Any,
                   q_entropy: Any, first_obs: Any, nodes: Any, values: Any, code: Any,
                   consts: Any, shape: Any, low: Any, span: Any, q: Any, visits: Any,
                   forced: Any, ints: Any, floats: Any, pushes: Any, costs: Any,
                   returns: Any) -> tuple[int, int, bool]:
    """Algorithm 3's training episodes in one call: (episodes run, steps, stopped early).

    The seeds, the Q Generator and its initial values come from the branch entropies as in
    ``dtcc.rl.episodes``. ``shape`` is the tree's ``[root, stack depth]``; ``low``/``span``
    the min-max stage (empty: identity); ``ints`` is ``[ε decays per step, auto rate,
    visit offset, bootstrap terminal, random ties, Δ_e or 0]`` and ``floats`` is ``[ε0, ε
    decay, q_low, q_high, α, γ]``. ``first_obs`` holds reset observations where numba
    cannot compute them (Acrobot), else it has no rows (its width is the observation's).
    This function allocates every scratch array; the episodes run in ``_train_loop``.
    """
    work, rng = np.zeros(14, dtype=np.uint64), np.zeros(4, dtype=np.uint64)
    seeds = np.empty(n_episodes, dtype=np.uint64)
    stream_seeds(train_entropy, train_entropy.size, np.uint64(0), work, seeds)
    seed_pcg64(q_entropy, q_entropy.size, work, rng)
    _initial_q(q, floats[2], floats[3], rng)
    n_obs = first_obs.shape[1]
    scratch = (np.empty(shape[1]), np.empty(max(ints[5], 1)), np.empty(4), np.empty(n_obs),
               np.empty(n_obs))
    return _train_loop(env, max_steps, seeds, first_obs, nodes, values, code, consts,
                       shape[0], low, span, q, visits, forced, ints, floats, pushes, costs,
                       returns, work, rng, rng.copy(), scratch)


@njit(cache=True, error_model="numpy", _nrt=False)
def _train_loop(env: int, max_steps: int, seeds: Any, first_obs: Any, nodes: Any,
                values: Any, code: Any, consts: Any, root: int, low: Any, span: Any, q: Any,
                visits: Any, forced: Any, ints: Any, floats: Any, pushes: Any, costs: Any,
                returns: Any, work: Any, rng: Any, qrng: Any,
                scratch: Any) -> tuple[int, int, bool]:
    """``train_episodes``' episode loop, compiled without reference counting.

    With NRT on, numba increments and decrements the count of every array each inlined
    helper receives, twice or more per step: about 30 atomic operations a step, most of
    the gap to C (see ``benchmarks/evaluation.py``). Here no array is created, so none
    needs counting: the caller owns them all for the call's duration.
    """
    stack, partials, state, obs, x = scratch
    per_step, auto, offset = ints[0] != 0, ints[1] != 0, ints[2]
    cut, random_ties, delta = ints[3] == 0, ints[4] != 0, ints[5]
    eps0, decay, alpha, gamma = floats[0], floats[1], floats[4], floats[5]
    epsilon, steps = eps0, 0
    for k in range(seeds.size):
        _start(env, seeds[k], k, first_obs, work, rng, state, obs)
        if not per_step:
            epsilon = eps0 * math.pow(decay, float(k))
        _features(obs, low, span, x)
        leaf = leaf_of(root, nodes, values, code, consts, x, stack)
        total, t = 0.0, 0
        while True:
            u = next_double(qrng)
            action = forced[leaf]
            if action < 0:
                action = _choose(q, leaf, u, epsilon, random_ties)
            push = pushes[action] if pushes.size else 0.0
            cost = costs[action] if costs.size else 0.0
            reward, terminated = step(env, state, action, push, cost, obs)
            t += 1
            total += reward
            _features(obs, low, span, x)
            nxt = leaf_of(root, nodes, values, code, consts, x, stack)
            visits[leaf, action] += 1
            n = visits[leaf, action]
            target = reward if terminated and cut else reward + gamma * _row_max(q, nxt)
            rate = 1.0 / (n + offset) if auto else alpha
            q[leaf, action] += rate * (target - q[leaf, action])
            if per_step:
                epsilon *= decay
            if terminated or t >= max_steps:
                break
            leaf = nxt
        returns[k] = total
        steps += t
        if _stalled(returns, k + 1, delta, partials):
            return k + 1, steps, True
    return seeds.size, steps, False


@njit(cache=True, error_model="numpy")
def greedy_episodes(env: int, max_steps: int, test_entropy: Any, first_obs: Any, nodes: Any,
                    values: Any, code: Any, consts: Any, shape: Any, low: Any, span: Any,
                    actions: Any, pushes: Any, costs: Any, counts: Any, returns: Any) -> int:
    """Test episodes (one per ``returns`` slot) with fixed leaf actions; the steps taken.

    Seeds come from the test branch's entropy, with the test stream's top bit set. As in
    ``train_episodes``, this function allocates and ``_greedy_loop`` runs the episodes.
    """
    work, rng = np.zeros(14, dtype=np.uint64), np.zeros(4, dtype=np.uint64)
    seeds = np.empty(returns.size, dtype=np.uint64)
    stream_seeds(test_entropy, test_entropy.size, np.uint64(1) << np.uint64(63), work, seeds)
    n_obs = first_obs.shape[1]
    scratch = (np.empty(shape[1]), np.empty(4), np.empty(n_obs), np.empty(n_obs))
    return _greedy_loop(env, max_steps, seeds, first_obs, nodes, values, code, consts,
                        shape[0], low, span, actions, pushes, costs, counts, returns, work,
                        rng, scratch)


@njit(cache=True, error_model="numpy", _nrt=False)
def _greedy_loop(env: int, max_steps: int, seeds: Any, first_obs: Any, nodes: Any,
                 values: Any, code: Any, consts: Any, root: int, low: Any, span: Any,
                 actions: Any, pushes: Any, costs: Any, counts: Any, returns: Any, work: Any,
                 rng: Any, scratch: Any) -> int:
    """``greedy_episodes``' episode loop, without reference counting (see ``_train_loop``)."""
    stack, state, obs, x = scratch
    steps = 0
    for k in range(seeds.size):
        _start(env, seeds[k], k, first_obs, work, rng, state, obs)
        total, t = 0.0, 0
        while True:
            _features(obs, low, span, x)
            leaf = leaf_of(root, nodes, values, code, consts, x, stack)
            counts[leaf] += 1
            action = actions[leaf]
            push = pushes[action] if pushes.size else 0.0
            cost = costs[action] if costs.size else 0.0
            reward, terminated = step(env, state, action, push, cost, obs)
            t += 1
            total += reward
            if terminated or t >= max_steps:
                break
        returns[k] = total
        steps += t
    return steps
