"""Grammatical Evolution over fixed-length integer genotypes, told fitness by its caller.

The search knows nothing of grammars, trees or environments: it breeds genotypes
(:mod:`dtcc.ge.genotype`) with the operators of thesis chapter 3.2
(:mod:`dtcc.ge.operators`) and keeps the population in an ask/tell object
(:mod:`dtcc.ge.search`) that holds no random generator of its own. The one module that
joins genotypes to grammars and trees is :mod:`dtcc.ge.direct`, the mapping that builds a
phenotype's IR tree in the derivation walk itself.
"""

from dtcc.ge.genotype import Genotype, Population, as_population, random_population
from dtcc.ge.operators import (
    CROSSOVER,
    MUTATION,
    REPLACEMENT,
    SELECTION,
    CrossoverOp,
    MutationOp,
    ReplacementOp,
    SelectionOp,
    elite_mask,
    no_crossover,
    one_point,
    replace_generation,
    replace_pairs,
    replace_parents,
    resolve,
    tournament,
    uniform_mutation,
)
from dtcc.ge.search import STATE_FORMAT, GEParams, GrammaticalEvolution

__all__ = [
    "CROSSOVER",
    "MUTATION",
    "REPLACEMENT",
    "SELECTION",
    "STATE_FORMAT",
    "CrossoverOp",
    "GEParams",
    "Genotype",
    "GrammaticalEvolution",
    "MutationOp",
    "Population",
    "ReplacementOp",
    "SelectionOp",
    "as_population",
    "elite_mask",
    "no_crossover",
    "one_point",
    "random_population",
    "replace_generation",
    "replace_pairs",
    "replace_parents",
    "resolve",
    "tournament",
    "uniform_mutation",
]
