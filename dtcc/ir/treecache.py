"""Phenotype text → typed tree, cached: what every worker that parses phenotypes holds.

Populations repeat phenotypes a lot, and parsing a 1024-codon phenotype costs about as much
as a generation's share of environment steps, so each worker keeps the trees it has read.
One cache serves every run kind (episodes, teams), with one size limit.
"""

from __future__ import annotations

from typing import Final

from dtcc.errors import DtccError
from dtcc.ir.limits import DepthError
from dtcc.ir.nodes import Tree
from dtcc.ir.parse import parse
from dtcc.ir.program import Signature

__all__ = ["CACHE_LIMIT", "TreeCache"]

CACHE_LIMIT: Final = 50_000
"""Trees a cache holds before it starts again (a few hundred MB at worst)."""


class TreeCache:
    """The tree of a phenotype; None if it is too deep; an error if the DSL rejects it."""

    def __init__(self, signature: Signature, grammar_name: str = "") -> None:
        self.signature, self.grammar_name = signature, grammar_name
        self._cache: dict[str, Tree | None] = {}

    def __call__(self, text: str) -> Tree | None:
        """The tree of ``text`` (parsed once; the same object while cached)."""
        if text in self._cache:
            return self._cache[text]
        try:
            tree: Tree | None = parse(text, self.signature)
        except DepthError:
            tree = None
        except DtccError as exc:
            raise DtccError(f"grammar {self.grammar_name}".strip(),
                            f"produced a phenotype the policy DSL rejects: {exc}") from exc
        if len(self._cache) >= CACHE_LIMIT:
            self._cache.clear()
        self._cache[text] = tree
        return tree
