"""The grammar model the loader builds: frozen, hashable values with source positions.

Positions (``line``, ``column``, 1-based) are kept for error messages only and take no part
in equality, so two grammars that say the same thing compare equal wherever they were
written.
"""

from __future__ import annotations

import bisect
import decimal
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from decimal import Decimal
from typing import overload

__all__ = [
    "Alternative",
    "Choices",
    "Grid",
    "GrammarStats",
    "GrammarWarning",
    "Listed",
    "Mapping",
    "NonTerminal",
    "Rule",
    "Symbol",
    "Terminal",
    "format_decimal",
]

# Grid points are computed exactly: enough digits for any literal a grammar author types.
_EXACT = decimal.Context(prec=400, Emax=999_999, Emin=-999_999)


def format_decimal(value: Decimal) -> str:
    """The shortest plain decimal for ``value`` (``-3.3``, ``0.001``, ``0``), never ``1E+1``.

    A signed literal reaches the policy DSL as one constant, so the text must be a plain
    number a reader recognises; exponents and trailing zeros would only add noise.
    """
    if value.is_zero():
        return "0"
    text = format(value.normalize(_EXACT), "f")
    return text


@dataclass(frozen=True, slots=True)
class Terminal:
    """Literal text copied to the phenotype."""

    text: str


@dataclass(frozen=True, slots=True)
class NonTerminal:
    """A reference ``<name>`` to a rule (the name is stored without brackets)."""

    name: str
    line: int = field(default=0, compare=False)
    column: int = field(default=0, compare=False)


Symbol = Terminal | NonTerminal


@dataclass(frozen=True, slots=True)
class Alternative:
    """One production: terminals and nonterminals in order (adjacent terminals merged)."""

    symbols: tuple[Symbol, ...]
    line: int = field(default=0, compare=False)
    column: int = field(default=0, compare=False)
    nonterminals: tuple[NonTerminal, ...] = field(init=False, repr=False, compare=False)
    """The rule references, in order; what the mapper must expand after this choice (kept,
    not recomputed: every whole-grammar check walks them)."""

    def __post_init__(self) -> None:
        symbols = self.symbols
        if len(symbols) == 1 and symbols[0].__class__ is Terminal:
            refs: tuple[NonTerminal, ...] = ()  # most alternatives of a large rule
        else:
            refs = tuple([s for s in symbols if isinstance(s, NonTerminal)])
        object.__setattr__(self, "nonterminals", refs)

    def text(self) -> str:
        """The alternative written back as BNF-ish text (``<name>`` for references)."""
        return "".join(s.text if isinstance(s, Terminal) else f"<{s.name}>" for s in self.symbols)


@dataclass(frozen=True, slots=True)
class Listed:
    """Alternatives written out in the file (``a | b | <c>``)."""

    alternatives: tuple[Alternative, ...]

    def __len__(self) -> int:
        return len(self.alternatives)


@dataclass(frozen=True, slots=True)
class Grid:
    """A lazy run of numeric terminals: ``RANGE(start, stop, step)`` or ``GE_RANGE:n``.

    Choice ``k`` is the grid point ``start + k * step``, computed exactly in decimal from
    the literal texts, so ``RANGE(-1, 1, 0.001)`` never holds 2 000 strings and never
    prints ``0.30000000000000004``.  A grid may hold up to 2^62 points (``RANGE(0, 1e9,
    1e-9)`` loads and maps), but the mapper chooses ``codon % count``, so a GE run whose
    codons stay below ``codon_max`` only ever reaches the first ``codon_max`` points.
    """

    start: Decimal
    step: Decimal
    count: int
    line: int = field(default=0, compare=False)
    column: int = field(default=0, compare=False)

    def __len__(self) -> int:
        return self.count

    def value(self, k: int) -> Decimal:
        """The exact grid point of choice ``k`` (``0 <= k < count``)."""
        if not 0 <= k < self.count:
            raise IndexError(k)
        return _EXACT.add(self.start, _EXACT.multiply(self.step, Decimal(k)))

    def text(self, k: int) -> str:
        """The terminal text of choice ``k``, the shortest decimal of its grid point."""
        return format_decimal(self.value(k))


Segment = Listed | Grid


@dataclass(frozen=True, slots=True)
class Choices(Sequence[Alternative]):
    """A rule's production list: written alternatives and lazy grids, in file order.

    Indexing builds grid alternatives on demand, so a rule with a 2 001-point constant grid
    costs three numbers, not 2 001 objects.
    """

    segments: tuple[Segment, ...]
    _offsets: tuple[int, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        offsets, total = [], 0
        for segment in self.segments:
            offsets.append(total)
            total += len(segment)
        offsets.append(total)
        object.__setattr__(self, "_offsets", tuple(offsets))

    def __len__(self) -> int:
        return self._offsets[-1]

    @overload
    def __getitem__(self, index: int) -> Alternative: ...

    @overload
    def __getitem__(self, index: slice) -> Sequence[Alternative]: ...

    def __getitem__(self, index: int | slice) -> Alternative | Sequence[Alternative]:
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self)))]
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError(index)
        where = bisect.bisect_right(self._offsets, index) - 1
        segment, k = self.segments[where], index - self._offsets[where]
        if isinstance(segment, Listed):
            return segment.alternatives[k]
        return Alternative((Terminal(segment.text(k)),), segment.line, segment.column)

    def __iter__(self) -> Iterator[Alternative]:
        for i in range(len(self)):
            yield self[i]

    def locate(self, index: int) -> tuple[Segment, int]:
        """The segment holding choice ``index`` and the index inside it."""
        where = bisect.bisect_right(self._offsets, index) - 1
        return self.segments[where], index - self._offsets[where]

    @property
    def listed(self) -> Iterator[Alternative]:
        """The written-out alternatives only (grids hold no nonterminals)."""
        for segment in self.segments:
            if isinstance(segment, Listed):
                yield from segment.alternatives


@dataclass(frozen=True, slots=True)
class Rule:
    """``<name> ::= choices``; ``line``/``column`` point at the ``<`` of the head."""

    name: str
    choices: Choices
    line: int = field(default=0, compare=False)
    column: int = field(default=0, compare=False)


@dataclass(frozen=True, slots=True)
class GrammarWarning:
    """Something legal but probably unintended; ``where`` is ``file:line:column``."""

    where: str
    what: str
    kind: str = field(default="other", compare=False)
    """``"unused"`` (a rule the start symbol never reaches) or ``"unit"`` (a rule with one
    alternative); lets the CLI summarise the harmless kind instead of listing it."""

    def __str__(self) -> str:
        return f"{self.where}: {self.what}"


@dataclass(frozen=True, slots=True)
class Mapping:
    """The result of a successful genotype-to-phenotype mapping.

    ``used`` counts codon reads, so with wrapping it can exceed the genotype's length;
    ``wraps`` says how many times the reading restarted from the first codon.
    """

    phenotype: str
    used: int
    wraps: int


@dataclass(frozen=True, slots=True)
class GrammarStats:
    """Figures a grammar author checks before spending hours of evolution on a grammar."""

    rules: int
    """Number of rules."""
    alternatives: int
    """Total number of alternatives, grid points included."""
    min_depth: int
    """Minimum derivation-tree depth of the start symbol (a terminal-only rule has 1)."""
    expected_codons: float
    """Expected codons a uniformly random, unbounded genotype uses; ``inf`` if unbounded
    (recursion at or above the critical rate), ``nan`` if not computed (a recursive cycle
    of more than ``check.DENSE_LIMIT`` rules)."""
    min_codons: int = 0
    """Fewest codons any complete derivation reads: the shortest genotype that can map."""
