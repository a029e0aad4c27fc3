"""The genotype-to-phenotype mapping (thesis Algorithm 2), compiled for speed.

The thesis' code rewrites a phenotype string: find the first ``<rule>`` with a regex,
``str.replace`` it, once per codon, which is quadratic in the phenotype's length.  Here the
grammar is compiled once into integer rule ids and per-alternative pairs
``(leading text, rest reversed)``; mapping walks an explicit stack (leftmost derivation,
no recursion, so no ``RecursionError`` however deep the tree) and joins the terminals
once at the end.

Codon semantics follow Algorithm 2: every expansion reads one codon, including rules with
a single alternative (PonyGE2 does the same and warns "Unit productions consume GE
codons").  ``consume_unit=False`` skips the read for those rules.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from dtcc.grammar.model import (
    Alternative,
    Choices,
    Grid,
    Listed,
    Mapping,
    NonTerminal,
    Rule,
    Terminal,
)

__all__ = ["Compiled", "Cursor", "compile_rules"]

Item = int | str
Entry = tuple[str, tuple[Item, ...]]


class _Lazy(dict[int, Entry]):
    """Entries of a rule holding a grid, built on first use and kept (never all at once)."""

    __slots__ = ("choices", "index")

    def __init__(self, choices: Choices, index: dict[str, int]) -> None:
        super().__init__()
        self.choices = choices
        self.index = index

    def __missing__(self, k: int) -> Entry:
        segment, inner = self.choices.locate(k)
        if isinstance(segment, Grid):
            entry: Entry = (segment.text(inner), ())
        else:
            entry = _entry(segment.alternatives[inner], self.index)
        self[k] = entry
        return entry


def _entry(alternative: Alternative, index: dict[str, int]) -> Entry:
    symbols = alternative.symbols
    if not alternative.nonterminals:
        return "".join(s.text for s in symbols if isinstance(s, Terminal)), ()
    lead = 0
    while lead < len(symbols) and not isinstance(symbols[lead], NonTerminal):
        lead += 1
    prefix = "".join(s.text for s in symbols[:lead] if not isinstance(s, NonTerminal))
    rest = tuple(
        index[s.name] if isinstance(s, NonTerminal) else s.text for s in reversed(symbols[lead:])
    )
    return prefix, rest


class Cursor:
    """Where a derivation is in its genotype: the next codon, reads so far, restarts so far."""

    __slots__ = ("at", "codons", "consume_unit", "max_wraps", "used", "wraps")

    def __init__(self, genotype: Sequence[int] | np.ndarray, max_wraps: int = 0,
                 consume_unit: bool = True) -> None:
        self.codons: Sequence[int] = (
            genotype.tolist() if isinstance(genotype, np.ndarray) else genotype)
        self.max_wraps, self.consume_unit = max_wraps, consume_unit
        self.at = self.used = self.wraps = 0

    def choose(self, size: int) -> int | None:
        """The choice among ``size`` alternatives the next codon makes (None: ran out).

        The same reading rule as ``Compiled.expand``: one codon per expansion, a unit rule
        reads none unless ``consume_unit``, and reading may restart ``max_wraps`` times.
        """
        if size == 1 and not self.consume_unit:
            return 0
        if self.at == len(self.codons):
            if self.wraps >= self.max_wraps or not self.codons:
                return None
            self.wraps += 1
            self.at = 0
        k = self.codons[self.at] % size
        self.at += 1
        self.used += 1
        return k


# A sampling block: choices offset .. offset+count-1, all of the same minimum height.
Block = tuple[int, int, int]


@dataclass(frozen=True, slots=True)
class Compiled:
    """A grammar as integer tables: what ``Grammar.map`` and ``Grammar.sample`` run on."""

    start: int
    sizes: tuple[int, ...]
    tables: tuple[tuple[Entry, ...] | _Lazy, ...] = field(repr=False)
    blocks: tuple[tuple[Block, ...], ...] = field(repr=False)

    def run(
        self, genotype: Sequence[int] | np.ndarray, max_wraps: int = 0, consume_unit: bool = True
    ) -> Mapping | None:
        """Map a genotype; ``None`` when it runs out (after ``max_wraps`` restarts)."""
        cursor = Cursor(genotype, max_wraps, consume_unit)
        out: list[str] = []
        if not self.expand(self.start, cursor, out):
            return None
        return Mapping("".join(out), cursor.used, cursor.wraps)

    def expand(self, rule: int, cursor: Cursor, out: list[str]) -> bool:
        """Derive ``rule`` leftmost from the cursor's codons, appending its terminals to ``out``.

        False when the codons run out. ``run`` is this from the start rule; the direct
        genotype-to-IR builder (``dtcc.ge.direct``) calls it for the sub-derivations it
        reads as text, sharing one cursor so codons are read exactly as ``run`` reads them.
        """
        codons, max_wraps, consume_unit = cursor.codons, cursor.max_wraps, cursor.consume_unit
        sizes, tables = self.sizes, self.tables
        stack: list[Item] = [rule]
        pop, push, emit = stack.pop, stack.extend, out.append
        length, i, used, wraps = len(codons), cursor.at, cursor.used, cursor.wraps
        while stack:
            symbol = pop()
            if symbol.__class__ is str:
                emit(symbol)  # type: ignore[arg-type]
                continue
            size = sizes[symbol]  # type: ignore[index]
            if size == 1 and not consume_unit:
                k = 0
            else:
                if i == length:
                    if wraps >= max_wraps or length == 0:
                        return False
                    wraps += 1
                    i = 0
                k = codons[i] % size
                i += 1
                used += 1
            prefix, rest = tables[symbol][k]  # type: ignore[index]
            if prefix:
                emit(prefix)
            if rest:
                push(rest)
        cursor.at, cursor.used, cursor.wraps = i, used, wraps
        return True

    def sample(
        self, rng: np.random.Generator, max_depth: int, consume_unit: bool = True
    ) -> list[int]:
        """Codons of a random derivation: uniform choices, kept within ``max_depth``.

        An alternative is eligible when its minimum height fits the depth still available;
        if none fits, the shallowest ones are used, so the derivation always terminates.
        Each codon is the choice index itself, so ``run`` reproduces the derivation.
        """
        codons: list[int] = []
        stack: list[tuple[int, int]] = [(self.start, 0)]
        while stack:
            rule, level = stack.pop()
            blocks = self.blocks[rule]
            budget = max_depth - level
            fit = [b for b in blocks if b[2] <= budget]
            if not fit:
                lowest = min(b[2] for b in blocks)
                fit = [b for b in blocks if b[2] == lowest]
            u = int(rng.integers(sum(b[1] for b in fit)))
            for offset, count, _ in fit:
                if u < count:
                    k = offset + u
                    break
                u -= count
            if self.sizes[rule] > 1 or consume_unit:
                codons.append(k)
            for item in self.tables[rule][k][1]:
                if item.__class__ is int:
                    stack.append((item, level + 1))  # type: ignore[arg-type]
        return codons


def compile_rules(rules: tuple[Rule, ...], depths: dict[str, int]) -> Compiled:
    """Compile checked rules (every reference defined, every rule terminating)."""
    index = {rule.name: i for i, rule in enumerate(rules)}
    tables: list[tuple[Entry, ...] | _Lazy] = []
    blocks: list[tuple[Block, ...]] = []
    for rule in rules:
        segments = rule.choices.segments
        if all(isinstance(s, Listed) for s in segments):
            tables.append(tuple(_entry(a, index) for a in rule.choices.listed))
        else:
            tables.append(_Lazy(rule.choices, index))
        blocks.append(_blocks(rule, depths))
    return Compiled(
        index[rules[0].name], tuple(len(r.choices) for r in rules), tuple(tables), tuple(blocks)
    )


def _blocks(rule: Rule, depths: dict[str, int]) -> tuple[Block, ...]:
    """Runs of consecutive choices of equal minimum height.

    Sampling from a rule of 100 000 terminals then looks at one block, not 100 000; a
    draw maps to the same choice either way.
    """
    out: list[Block] = []
    offset = 0
    for segment in rule.choices.segments:
        if isinstance(segment, Grid):
            _extend(out, offset, segment.count, 1)
        else:
            for k, alternative in enumerate(segment.alternatives):
                refs = alternative.nonterminals
                height = 1 + max(depths[r.name] for r in refs) if refs else 1
                _extend(out, offset + k, 1, height)
        offset += len(segment)
    return tuple(out)


def _extend(blocks: list[Block], offset: int, count: int, height: int) -> None:
    if blocks and blocks[-1][2] == height and blocks[-1][0] + blocks[-1][1] == offset:
        blocks[-1] = (blocks[-1][0], blocks[-1][1] + count, height)
    else:
        blocks.append((offset, count, height))
