"""A plain C training loop (gcc -O2) for benchmarks/evaluation.py: the yardstick of native.

It does the native kernel's work in C, nothing more and nothing less: numpy's SeedSequence
hashing for every episode's reset seed, the PCG64 stream for ε-greedy draws, CartPole-v1
or MountainCar-v0 dynamics in gymnasium's operation order, the tree compiled as nested
``if``s, ε-greedy leaves with random tie breaking and the Q update (fixed ε and α). The
benchmark asserts that it returns the same episode returns and Q-values as both backends,
so all three walk the very same trajectories. Benchmark-only: no part of dtcc uses it.
"""

from __future__ import annotations

import ctypes
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from dtcc.ir.nodes import BinOp, Compare, Const, Expr, Leaf, Neg, Split, Tree, Var

_PRELUDE = r"""
#include <math.h>
#include <stdint.h>
typedef unsigned __int128 u128;
#define MUL (((u128)0x2360ED051FC65DA4ULL << 64) | 0x4385DF649FCCF645ULL)
typedef struct { u128 state, inc; } pcg;
static inline uint64_t next64(pcg *r) {
    r->state = r->state * MUL + r->inc;
    uint64_t hi = (uint64_t)(r->state >> 64), lo = (uint64_t)r->state, v = hi ^ lo;
    unsigned rot = (unsigned)(hi >> 58);
    return (v >> rot) | (v << ((64 - rot) & 63));
}
static inline double next_double(pcg *r) { return (next64(r) >> 11) * (1.0 / 9007199254740992.0); }
static uint32_t hashmix(uint32_t v, uint32_t *h) { v ^= *h; *h *= 0x931e8875u; v *= *h; return v ^ (v >> 16); }
static uint32_t mix(uint32_t x, uint32_t y) { uint32_t r = 0xca01f9ddu * x - 0x4973f715u * y; return r ^ (r >> 16); }
static void pool_of(const uint32_t *e, int n, uint32_t p[4]) {
    uint32_t h = 0x43b0d7e5u;
    for (int i = 0; i < 4; i++) p[i] = hashmix(i < n ? e[i] : 0, &h);
    for (int s = 0; s < 4; s++) for (int d = 0; d < 4; d++) if (s != d) p[d] = mix(p[d], hashmix(p[s], &h));
    for (int s = 4; s < n; s++) for (int d = 0; d < 4; d++) p[d] = mix(p[d], hashmix(e[s], &h));
}
static void generate(const uint32_t p[4], uint32_t *out, int n) {
    uint32_t h = 0x8b51f9ddu;
    for (int i = 0; i < n; i++) { uint32_t v = p[i % 4] ^ h; h *= 0x58f38dedu; v *= h; out[i] = v ^ (v >> 16); }
}
static void seed_pcg(const uint32_t *e, int n, pcg *r) {
    uint32_t p[4], w[8]; pool_of(e, n, p); generate(p, w, 8);
    uint64_t v[4]; for (int k = 0; k < 4; k++) v[k] = w[2*k] | ((uint64_t)w[2*k+1] << 32);
    r->state = 0; r->inc = ((((u128)v[2] << 64) | v[3]) << 1) | 1;
    r->state = r->state * MUL + r->inc; r->state += ((u128)v[0] << 64) | v[1];
    r->state = r->state * MUL + r->inc;
}
static void reset_rng(uint64_t seed, pcg *r) {
    uint32_t e[2] = {(uint32_t)seed, (uint32_t)(seed >> 32)}; seed_pcg(e, (seed >> 32) ? 2 : 1, r);
}
static double clampd(double x, double lo, double hi) { if (lo > x) x = lo; if (hi < x) x = hi; return x; }
static int step(int env, double *s, int a, double *obs, double *reward) {
    if (env == 0) {
        double force = a == 1 ? 10.0 : -10.0, c = cos(s[2]), sn = sin(s[2]);
        double temp = (force + 0.05 * (s[3] * s[3]) * sn) / 1.1;
        double tacc = (9.8 * sn - c * temp) / (0.5 * (4.0 / 3.0 - 0.1 * (c * c) / 1.1));
        double xacc = temp - 0.05 * tacc * c / 1.1;
        double x = s[0], xd = s[1], th = s[2], thd = s[3];
        s[0] = x + 0.02 * xd; s[1] = xd + 0.02 * xacc; s[2] = th + 0.02 * thd; s[3] = thd + 0.02 * tacc;
        for (int i = 0; i < 4; i++) obs[i] = (double)(float)s[i];
        *reward = 1.0;
        return s[0] < -2.4 || s[0] > 2.4 || s[2] < -THETA || s[2] > THETA;
    }
    double p = s[0], v = s[1];
    v += (a - 1) * 0.001 + cos(3 * p) * (-0.0025);
    v = clampd(v, -0.07, 0.07); p += v; p = clampd(p, -1.2, 0.6);
    if (p == -1.2 && v < 0) v = 0.0;
    s[0] = p; s[1] = v; obs[0] = (double)(float)p; obs[1] = (double)(float)v;
    *reward = -1.0;
    return p >= 0.5 && v >= 0.0;
}
"""

_LOOP = r"""
static int leaf_of(const double *x) {
%(tree)s
}
long run(int env, int n_episodes, int max_steps, const uint32_t *train_e, int n_train,
         const uint32_t *q_e, int n_q, double *q, long *visits, int n_actions, double eps,
         double alpha, double gamma, double *returns) {
    uint32_t p[4], w[2]; pool_of(train_e, n_train, p);
    pcg qr; seed_pcg(q_e, n_q, &qr);
    for (int i = 0; i < %(rows)d * n_actions; i++) q[i] = -1.0 + 2.0 * next_double(&qr);
    long steps = 0; uint32_t h = 0x8b51f9ddu; int word = 0;
    for (int k = 0; k < n_episodes; k++) {
        for (int j = 0; j < 2; j++, word++) { uint32_t v = p[word %% 4] ^ h; h *= 0x58f38dedu; v *= h; w[j] = v ^ (v >> 16); }
        uint64_t seed = ((uint64_t)w[0] | ((uint64_t)w[1] << 32)) >> 1;
        pcg r; reset_rng(seed, &r); double s[4] = {0, 0, 0, 0}, obs[4];
        int width = env == 0 ? 4 : 2;
        if (env == 0) for (int i = 0; i < 4; i++) s[i] = -0.05 + 0.1 * next_double(&r);
        else s[0] = -0.6 + (-0.4 - (-0.6)) * next_double(&r);
        for (int i = 0; i < width; i++) obs[i] = (double)(float)s[i];
        int leaf = leaf_of(obs), t = 0; double total = 0.0;
        for (;;) {
            double u = next_double(&qr), *row = q + leaf * n_actions; int a;
            if (u < eps) { a = (int)(u / eps * n_actions); if (a > n_actions - 1) a = n_actions - 1; }
            else {
                double top = row[0]; a = 0; int count = 0;
                for (int i = 1; i < n_actions; i++) if (row[i] > top) { top = row[i]; a = i; }
                for (int i = 0; i < n_actions; i++) count += row[i] == top;
                if (count > 1) {
                    int pick = (int)((u - eps) / (1.0 - eps) * count); if (pick > count - 1) pick = count - 1;
                    for (int i = 0; i < n_actions; i++) if (row[i] == top && pick-- == 0) { a = i; break; }
                }
            }
            double reward; int done = step(env, s, a, obs, &reward);
            t++; total += reward;
            int next = leaf_of(obs);
            visits[leaf * n_actions + a]++;
            double best = q[next * n_actions];
            for (int i = 1; i < n_actions; i++) if (q[next * n_actions + i] > best) best = q[next * n_actions + i];
            row[a] += alpha * (reward + gamma * best - row[a]);
            if (done || t >= max_steps) break;
            leaf = next;
        }
        returns[k] = total; steps += t;
    }
    return steps;
}
"""


def _expr(node: Expr) -> str:
    match node:
        case Const(value=value):
            return f"({value!r})"
        case Var(index=index):
            return f"x[{index}]"
        case Neg(operand=operand):
            return f"(-{_expr(operand)})"
        case BinOp(op=op, left=left, right=right):
            return f"({_expr(left)} {op} {_expr(right)})"
        case _:
            raise TypeError(f"the C reference has no {type(node).__name__}")


def _tree(node: Tree, pad: str) -> str:
    match node:
        case Leaf(id=leaf_id):
            return f"{pad}return {leaf_id};"
        case Split(test=Compare(op=op, left=left, right=right), then=then, other=other):
            return (f"{pad}if ({_expr(left)} {op} {_expr(right)}) {{\n{_tree(then, pad + '  ')}"
                    f"\n{pad}}} else {{\n{_tree(other, pad + '  ')}\n{pad}}}")
        case _:
            raise TypeError(f"not a tree node: {type(node).__name__}")


class CReference:
    """One tree compiled into the C loop; ``train`` runs its episodes (no Python per step)."""

    def __init__(self, tree: Tree, n_rows: int, theta: float, workdir: Path | None = None):
        source = _PRELUDE.replace("THETA", repr(theta)) + _LOOP % {
            "tree": _tree(tree, "  "), "rows": n_rows}
        self._dir = Path(workdir or tempfile.mkdtemp(prefix="dtcc-cref-"))
        c_file, so_file = self._dir / "loop.c", self._dir / "loop.so"
        c_file.write_text(source)
        subprocess.run(["gcc", "-O2", "-std=gnu11", "-shared", "-fPIC", str(c_file), "-o",
                        str(so_file), "-lm"], check=True)
        self._run = ctypes.CDLL(str(so_file)).run
        self._run.restype = ctypes.c_long
        self.n_rows = n_rows

    def train(self, env: int, n_episodes: int, max_steps: int, train_entropy: np.ndarray[Any, Any],
              q_entropy: np.ndarray[Any, Any], n_actions: int, eps: float, alpha: float,
              gamma: float) -> tuple[int, np.ndarray[Any, Any], np.ndarray[Any, Any]]:
        """Steps, episode returns and final Q-values of one training run."""
        q = np.zeros(self.n_rows * n_actions)
        visits = np.zeros(self.n_rows * n_actions, dtype=np.int64)
        returns = np.zeros(n_episodes)
        train = np.ascontiguousarray(train_entropy, dtype=np.uint32)
        qe = np.ascontiguousarray(q_entropy, dtype=np.uint32)
        ptr = np.ctypeslib.as_ctypes
        steps = self._run(env, n_episodes, max_steps, ptr(train), len(train), ptr(qe), len(qe),
                          ptr(q), ptr(visits), n_actions, ctypes.c_double(eps),
                          ctypes.c_double(alpha), ctypes.c_double(gamma), ptr(returns))
        return int(steps), returns, q.reshape(self.n_rows, n_actions)
