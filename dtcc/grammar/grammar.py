"""The ``Grammar`` object and the two ways to get one, ``load`` and ``loads``."""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable, Sequence
from collections.abc import Mapping as AbcMapping
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path

import numpy as np

from dtcc.errors import GrammarError
from dtcc.grammar.check import check_rules, expected_codons, min_codons, warnings_for
from dtcc.grammar.mapping import Compiled, compile_rules
from dtcc.grammar.model import GrammarStats, GrammarWarning, Mapping, Rule
from dtcc.grammar.parse import parse_rules

__all__ = ["DEFAULT_SAMPLE_DEPTH", "Grammar", "Progress", "load", "loads"]

DEFAULT_SAMPLE_DEPTH = 20
"""Default derivation depth bound for ``Grammar.sample`` (about 10 if-levels for the
thesis grammars, whose trees spend two derivation levels per tree level)."""


@dataclass(frozen=True, eq=False)
class Grammar:
    """A checked, compiled BNF grammar: the search space GE explores.

    ``sha256`` is the hash of the file's bytes (of the UTF-8 text for ``loads``), so a
    policy's provenance pins exactly which grammar produced it.  A grammar pickles (plain
    containers only), so process-pool workers can receive it instead of re-parsing.
    """

    start: str
    rules: AbcMapping[str, Rule]
    warnings: tuple[GrammarWarning, ...]
    path: str | None
    sha256: str
    name: str
    _depths: AbcMapping[str, int] = field(repr=False)
    _compiled: Compiled = field(repr=False)

    def map(
        self,
        genotype: Sequence[int] | np.ndarray,
        max_wraps: int = 0,
        consume_unit: bool = True,
    ) -> Mapping | None:
        """Map a genotype to its phenotype (thesis Algorithm 2).

        Args:
            genotype: Codons (non-negative ints); a list, tuple or numpy integer array.
            max_wraps: How many times reading may restart from the first codon when the
                derivation is unfinished; the thesis uses none.
            consume_unit: Whether a rule with one alternative reads a codon (the thesis and
                PonyGE2 do); ``False`` expands such rules for free.

        Returns:
            The phenotype with the codons used, or ``None`` when the genotype runs out
            (an invalid individual; the thesis gives it fitness -1000).
        """
        return self._compiled.run(genotype, max_wraps, consume_unit)

    @property
    def compiled(self) -> Compiled:
        """The integer tables the mapping runs on (for ``dtcc.ge.direct``'s shared walk)."""
        return self._compiled

    def stats(self, consume_unit: bool = True) -> GrammarStats:
        """Size figures; the expected codon count is exact (branching-process analysis)."""
        return GrammarStats(
            rules=len(self.rules),
            alternatives=sum(len(rule.choices) for rule in self.rules.values()),
            min_depth=self._depths[self.start],
            expected_codons=expected_codons(self.rules, self.start, consume_unit),
            min_codons=int(min_codons(self.rules, consume_unit)[self.start]),
        )

    def min_depth(self, rule: str) -> int:
        """Minimum derivation-tree depth of ``rule`` (a terminal-only alternative is 1)."""
        return self._depths[rule]

    def sample_genotype(
        self, rng: np.random.Generator, max_depth: int = DEFAULT_SAMPLE_DEPTH
    ) -> list[int]:
        """Codons of a random valid derivation (uniform choices, depth-bounded).

        ``max_depth`` bounds the derivation tree; it is soft only when the grammar's
        minimum depth exceeds it, and then the shallowest derivation is returned.
        """
        return self._compiled.sample(rng, max_depth)

    def sample(self, rng: np.random.Generator, max_depth: int = DEFAULT_SAMPLE_DEPTH) -> str:
        """A random valid phenotype, for grammar authors to see what the grammar says."""
        mapped = self.map(self.sample_genotype(rng, max_depth))
        assert mapped is not None  # the sampled codons are an exact derivation
        return mapped.phenotype


Progress = Callable[[str], None]
"""Told the name of each loading stage as it starts (``dtcc grammar check`` logs them)."""


def loads(
    text: str,
    name: str = "<string>",
    bindings: AbcMapping[str, int] | None = None,
    progress: Progress | None = None,
) -> Grammar:
    """Load a grammar from text; ``name`` is what error messages call the file.

    Raises:
        GrammarError: ``name:line:column: what`` for any defect in the grammar.
    """
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return _build(text, name, None, digest, bindings, progress)


def load(
    path: str | PathLike[str],
    bindings: AbcMapping[str, int] | None = None,
    progress: Progress | None = None,
) -> Grammar:
    """Load a grammar file; ``bindings`` gives ``GE_RANGE:name`` values (``n_inputs``...).

    ``progress``, if given, is called with each stage's name as it starts.

    Raises:
        GrammarError: if the file cannot be read or the grammar is malformed.
    """
    where = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise GrammarError(where, f"cannot read grammar: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise GrammarError(where, f"not UTF-8 text (byte {exc.start})") from None
    return _build(text, where, where, hashlib.sha256(data).hexdigest(), bindings, progress)


def _build(
    text: str,
    name: str,
    path: str | None,
    digest: str,
    bindings: AbcMapping[str, int] | None,
    progress: Progress | None,
) -> Grammar:
    tell = progress or (lambda stage: None)
    text = text.removeprefix("\ufeff")
    tell(f"parsing {len(text):,} characters")
    rules = parse_rules(text, name, bindings)
    tell(f"checking {len(rules):,} rules")
    depths = check_rules(rules, name, text)
    assert all(not math.isinf(d) for d in depths.values())
    tell("compiling")
    return Grammar(
        start=rules[0].name,
        rules={rule.name: rule for rule in rules},
        warnings=warnings_for(rules, name),
        path=path,
        sha256=digest,
        name=name,
        _depths=dict(depths),
        _compiled=compile_rules(rules, depths),
    )
