"""Genotype → the kernels' flat arrays in one compiled walk: no IR tree, no phenotype text.

With the native backend, mapping a 1024-codon genotype with ``dtcc.ge.direct`` (≈185 µs)
and lowering its tree (≈40 µs) cost about three times the kernel run that evaluates it.
The derivation needs no Python objects: which alternative each codon picks, where each
split's children go, and which test each split holds. So the walk runs in numba and gives,
per split, a *key* naming its test's choices (test alternative and picks, mixed radix).
Keys are resolved to lowered test rows through a table filled on first sight: the test is
spelled and read by ``DirectMapper.test`` (the parser decides what a test means, as on the
Python path) and lowered by ``lower_test``. A second compiled pass copies the rows into the
arrays ``lower`` gives. The phenotype text and the tree are made only when asked for (a
new best, an error), by ``DirectMapper`` from the same genotype.

The arrays equal ``lower(DirectMapper(genotype).tree)``'s and ``fixed_actions``' (checked
by ``tests/rl/native/test_genomap.py`` on random and mutated genotypes of every native
grammar, with and without wrapping); ``None`` where ``DirectMapper`` gives None, and
``DEFER`` where it gives no tree (too deep, or a test the DSL does not read).
"""

from __future__ import annotations

import bisect
from typing import Any, Final

import numpy as np

from dtcc.ge.direct import LEAF, PASS, DirectMapper
from dtcc.ir.limits import MAX_SPLIT_DEPTH
from dtcc.ir.nodes import Output
from dtcc.jit import njit
from dtcc.rl.native.flat import FlatGenome
from dtcc.rl.native.lower import LINEAR, OPCODES, lower_test

__all__ = ["DEFER", "FlatGenome", "FlatMapper"]

_Array = np.ndarray[Any, Any]
_OK, _RAN_OUT, _DEEP = 0, 1, 2
_CONST: Final = OPCODES["const"]
_KEY_LIMIT: Final = 1 << 62
_TABLE_LIMIT: Final = 500_000
DEFER: Final = object()
"""What ``FlatMapper`` returns where the genotype needs ``DirectMapper``'s own answer."""


@njit(cache=True, inline="always")
def _read(codons: _Array, at: int, wraps: int, max_wraps: int, n: int) -> tuple[int, int, int]:
    """``Cursor.choose``: the pick among ``n`` (-1: ran out), the new position and wraps."""
    if at == codons.size:
        if wraps >= max_wraps or codons.size == 0:
            return -1, at, wraps
        wraps, at = wraps + 1, 0
    return codons[at] % n, at + 1, wraps


@njit(cache=True)
def _walk(codons: _Array, max_wraps: int, start: int, rules: _Array, alts: _Array,
          tests: _Array, test_alts: _Array, pick_sizes: _Array, max_depth: int,
          links: _Array, keys: _Array, plans: _Array, todo: _Array, counts: _Array) -> int:
    """The leftmost derivation of ``DirectMapper._derive``, as integers.

    ``rules[r]`` = (first alternative, count) of tree rule r; ``alts[j]`` = (kind, a, b, c);
    ``tests[t]`` = (first test alternative, count); ``test_alts[u]`` = (first pick size,
    picks, key base). Writes each split's children to ``links`` (a split row, or ``~leaf``),
    its test key, each leaf's output index, and ``counts`` = (splits, leaves, root).
    """
    at, wraps, n_splits, n_leaves, root, deep = 0, 0, 0, 0, 0, False
    todo[0, 0], todo[0, 1], todo[0, 2], todo[0, 3] = start, 0, -1, 0
    top = 1
    while top > 0:
        top -= 1
        rule, level, parent, side = todo[top, 0], todo[top, 1], todo[top, 2], todo[top, 3]
        k, at, wraps = _read(codons, at, wraps, max_wraps, rules[rule, 1])
        if k < 0:
            return _RAN_OUT
        j = rules[rule, 0] + k
        kind = alts[j, 0]
        if kind == PASS:
            todo[top, 0] = alts[j, 1]
            top += 1
        elif kind == LEAF:
            plans[n_leaves] = alts[j, 1]
            if parent >= 0:
                links[parent, side] = ~n_leaves
            else:
                root = ~n_leaves
            n_leaves += 1
        else:
            test = alts[j, 1]
            k, at, wraps = _read(codons, at, wraps, max_wraps, tests[test, 1])
            if k < 0:
                return _RAN_OUT
            u = tests[test, 0] + k
            local = 0
            for q in range(test_alts[u, 1]):
                size = pick_sizes[test_alts[u, 0] + q]
                pick, at, wraps = _read(codons, at, wraps, max_wraps, size)
                if pick < 0:
                    return _RAN_OUT
                local = local * size + pick
            keys[n_splits] = test_alts[u, 2] + local
            if parent >= 0:
                links[parent, side] = n_splits
            deep = deep or level + 1 > max_depth
            todo[top, 0], todo[top, 1], todo[top, 2], todo[top, 3] = alts[j, 3], level + 1, \
                n_splits, 1
            todo[top + 1, 0], todo[top + 1, 1] = alts[j, 2], level + 1
            todo[top + 1, 2], todo[top + 1, 3] = n_splits, 0
            top += 2
            n_splits += 1
    counts[0], counts[1], counts[2] = n_splits, n_leaves, root
    return _DEEP if deep else _OK


@njit(cache=True)
def _assemble(links: _Array, ids: _Array, rows: _Array, values: _Array, needs: _Array,
              spans: _Array, code_pool: _Array, const_pool: _Array
              ) -> tuple[_Array, _Array, _Array, _Array, int]:
    """``lower``'s arrays from the splits' test ids; ``spans[t]`` = (code at, n, consts at, n)."""
    n = ids.size
    n_code, n_const = 0, 0
    for i in range(n):
        n_code += spans[ids[i], 1]
        n_const += spans[ids[i], 3]
    nodes = np.empty((n, 7), dtype=np.int64)
    out_values = np.empty(n)
    code = np.empty((n_code, 2), dtype=np.int64)
    consts = np.empty(n_const)
    cp, kp, stack = 0, 0, 2
    for i in range(n):
        t = ids[i]
        for c in range(5):
            nodes[i, c] = rows[t, c]
        if rows[t, 0] == 0:
            nodes[i, 3] += cp
            nodes[i, 4] += cp
        elif rows[t, 0] == LINEAR:
            nodes[i, 3] += kp
            nodes[i, 4] += kp
        nodes[i, 5], nodes[i, 6] = links[i, 0], links[i, 1]
        out_values[i] = values[t]
        stack = max(stack, needs[t])
        for q in range(spans[t, 1]):
            op, arg = code_pool[spans[t, 0] + q, 0], code_pool[spans[t, 0] + q, 1]
            code[cp, 0], code[cp, 1] = op, arg + kp if op == _CONST else arg
            cp += 1
        for q in range(spans[t, 3]):
            consts[kp] = const_pool[spans[t, 2] + q]
            kp += 1
    return nodes, out_values, code, consts, stack


class _Grow:
    """A numpy array that doubles when full (the lowered tests' tables)."""

    __slots__ = ("data", "size")

    def __init__(self, width: int, dtype: type) -> None:
        self.data: _Array = np.zeros((64, width) if width else 64, dtype=dtype)
        self.size = 0

    def extend(self, rows: list[Any]) -> int:
        """Append rows; returns where they start."""
        at = self.size
        while at + len(rows) > len(self.data):
            grown = np.zeros((2 * len(self.data), *self.data.shape[1:]), dtype=self.data.dtype)
            grown[:at] = self.data[:at]
            self.data = grown
        if rows:
            self.data[at:at + len(rows)] = rows
        self.size = at + len(rows)
        return at


class _Tests:
    """Lowered tests by key, filled on first sight (``lower_test`` of ``DirectMapper.test``)."""

    def __init__(self) -> None:
        self.index: dict[int, int] = {}
        self.rows, self.spans = _Grow(5, np.int64), _Grow(4, np.int64)
        self.code, self.needs = _Grow(2, np.int64), _Grow(0, np.int64)
        self.values, self.consts = _Grow(0, np.float64), _Grow(0, np.float64)

    def add(self, key: int, lowered: tuple[list[int], float, int, list[tuple[int, int]],
                                           list[float]]) -> int:
        row, value, need, code, consts = lowered
        at_code, at_const = self.code.extend(code), self.consts.extend(consts)
        self.spans.extend([[at_code, len(code), at_const, len(consts)]])
        self.values.extend([value])
        self.needs.extend([need])
        t = self.index[key] = self.rows.extend([row])
        return t


class FlatMapper:
    """``DirectMapper``'s derivation straight to kernel arrays (see the module doc)."""

    def __init__(self, direct: DirectMapper, max_wraps: int, tables: tuple[_Array, ...],
                 bases: list[tuple[int, int, int, tuple[int, ...]]],
                 outputs: tuple[Output, ...]) -> None:
        self.direct, self.max_wraps, self.outputs = direct, max_wraps, outputs
        self._tables, self._bases = tables, bases
        self._starts = [b[0] for b in bases]
        self._tests = _Tests()
        self._buffers = self._allocate(1024)

    @staticmethod
    def of(direct: DirectMapper, max_wraps: int) -> FlatMapper | None:
        """The compiled walker of ``direct``'s grammar; None if a test rule is not flat.

        Also None when the keys of a test rule would not fit in 62 bits.
        """
        steps, outputs = direct.steps()
        n_rules = len(direct.grammar.rules)
        rules = np.zeros((n_rules, 2), dtype=np.int64)
        alts: list[tuple[int, int, int, int]] = []
        test_rules: set[int] = set()
        for rule, row in steps.items():
            rules[rule] = (len(alts), len(row))
            alts += row
            test_rules.update(a for kind, a, _, _ in row if kind not in (PASS, LEAF))
        tests = np.zeros((max(test_rules, default=0) + 1, 2), dtype=np.int64)
        test_alts: list[tuple[int, int, int]] = []
        sizes: list[int] = []
        bases: list[tuple[int, int, int, tuple[int, ...]]] = []  # key base, rule, k, sizes
        base = 0
        for test in sorted(test_rules):
            picks = direct.test_picks(test)
            if picks is None:
                return None
            tests[test] = (len(test_alts), len(picks))
            for k, counts in enumerate(picks):
                test_alts.append((len(sizes), len(counts), base))
                bases.append((base, test, k, counts))
                sizes += counts
                base += int(np.prod(counts, dtype=object))
                if base >= _KEY_LIMIT:
                    return None
        tables = (rules, np.array(alts, dtype=np.int64).reshape(-1, 4), tests,
                  np.array(test_alts, dtype=np.int64).reshape(-1, 3),
                  np.array(sizes + [1], dtype=np.int64))
        return FlatMapper(direct, max_wraps, tables, bases, outputs)

    def fresh(self) -> FlatMapper:
        """This walker with buffers and a test table of its own, for one more worker.

        A Dask worker builds each thread's evaluator from the same unpickled arguments;
        threads sharing one walker's buffers would overwrite each other's splits between
        the two passes.
        """
        return FlatMapper(self.direct, self.max_wraps, self._tables, self._bases, self.outputs)

    def warm_up(self) -> None:
        """Load (or compile) both compiled passes now, on arguments of the real types.

        A run calls it before its workers fork, so they inherit the loaded code; otherwise
        each worker loads it from numba's cache on its first genotype (about a second).
        """
        links, keys, plans, todo, counts = self._buffers
        frozen = np.zeros(0, dtype=np.int64)
        frozen.flags.writeable = False  # GE's genotypes: a read-only array is another type
        for codons in (np.zeros(0, dtype=np.int64), frozen):  # no codons: runs out at once
            _walk(codons, self.max_wraps, self.direct.start, *self._tables, MAX_SPLIT_DEPTH,
                  links, keys, plans, todo, counts)
        t = self._tests
        _assemble(links[:0], np.zeros(0, dtype=np.int64), t.rows.data, t.values.data,
                  t.needs.data, t.spans.data, t.code.data, t.consts.data)

    def _allocate(self, codons: int) -> tuple[_Array, ...]:
        reads = (self.max_wraps + 1) * codons + 2
        return (np.zeros((reads, 2), dtype=np.int64), np.zeros(reads, dtype=np.int64),
                np.zeros(reads, dtype=np.int64), np.zeros((reads + 2, 4), dtype=np.int64),
                np.zeros(3, dtype=np.int64))

    def __call__(self, genotype: _Array) -> FlatGenome | None | object:
        """The genotype's kernel arrays; None if it maps to nothing; ``DEFER`` (see above)."""
        codons = np.ascontiguousarray(genotype, dtype=np.int64)
        if (self.max_wraps + 1) * codons.size + 2 > len(self._buffers[1]):
            self._buffers = self._allocate(codons.size)
        links, keys, plans, todo, counts = self._buffers
        status = _walk(codons, self.max_wraps, self.direct.start, *self._tables,
                       MAX_SPLIT_DEPTH, links, keys, plans, todo, counts)
        if status == _RAN_OUT:
            return None
        if status == _DEEP:
            return DEFER
        n_splits, n_leaves, root = counts.tolist()
        leaf_plans = plans[:n_leaves].copy()
        if n_splits == 0:
            return FlatGenome((np.zeros((0, 7), np.int64), np.zeros(0), np.zeros((0, 2), np.int64),
                               np.zeros(0), np.array([root, 1], dtype=np.int64)),
                              leaf_plans, self.outputs)
        ids = self._ids(keys[:n_splits])
        if ids is None:
            return DEFER
        t = self._tests
        nodes, values, code, consts, stack = _assemble(
            links[:n_splits], ids, t.rows.data, t.values.data, t.needs.data, t.spans.data,
            t.code.data, t.consts.data)
        return FlatGenome((nodes, values, code, consts, np.array([0, stack], dtype=np.int64)),
                          leaf_plans, self.outputs)

    def _ids(self, keys: _Array) -> _Array | None:
        """The test table rows of the splits' keys (None: a test the DSL does not read)."""
        found = keys.tolist()
        get = self._tests.index.get
        ids = [get(key, -1) for key in found]
        if -1 in ids:
            if len(self._tests.index) > _TABLE_LIMIT:
                self._tests = _Tests()
                ids = [-1] * len(ids)
            for i, key in enumerate(found):
                if ids[i] < 0:
                    row = self._resolve(key)
                    if row is None:
                        return None
                    ids[i] = row
        return np.array(ids, dtype=np.int64)

    def _resolve(self, key: int) -> int | None:
        """Decode a key, read and lower its test, and add it to the table."""
        if key in self._tests.index:
            return self._tests.index[key]
        base, rule, k, sizes = self._bases[bisect.bisect_right(self._starts, key) - 1]
        local, picks = key - base, []
        for size in reversed(sizes):
            local, pick = divmod(local, size)
            picks.append(pick)
        test = self.direct.test(rule, k, picks[::-1])
        return None if test is None else self._tests.add(key, lower_test(test))
