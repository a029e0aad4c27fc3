"""BNF grammars for Grammatical Evolution: load, check, map genotypes, sample phenotypes.

The dialect is PonyGE2's (see ``bnf.lark`` and ``parse.py`` for the exact whitespace and
quoting rules) plus ``RANGE(start, stop, step)`` for the thesis' constant grids.  The
grammar layer knows nothing of the policy DSL: any PonyGE2 grammar loads and maps.
"""

from dtcc.grammar.grammar import DEFAULT_SAMPLE_DEPTH, Grammar, load, loads
from dtcc.grammar.model import (
    Alternative,
    Choices,
    GrammarStats,
    GrammarWarning,
    Grid,
    Listed,
    Mapping,
    NonTerminal,
    Rule,
    Symbol,
    Terminal,
)
from dtcc.grammar.parse import KNOWN_BINDINGS

__all__ = [
    "DEFAULT_SAMPLE_DEPTH",
    "KNOWN_BINDINGS",
    "Alternative",
    "Choices",
    "Grammar",
    "GrammarStats",
    "GrammarWarning",
    "Grid",
    "Listed",
    "Mapping",
    "NonTerminal",
    "Rule",
    "Symbol",
    "Terminal",
    "load",
    "loads",
]
