"""Every phenotype the thesis grammars produce parses and type-checks against its task."""

from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.grammar import load
from dtcc.ir import Signature, parse, to_text
from dtcc.resources import grammar_path


def _names(n: int) -> tuple[str, ...]:
    return tuple(f"i{k}" for k in range(n))


SIGNATURES = {
    "cartpole_orthogonal": Signature(_names(4), "discrete", 2),
    "cartpole_oblique": Signature(_names(4), "discrete", 2),
    "mountaincar_orthogonal": Signature(_names(2), "discrete", 3),
    "mountaincar_oblique": Signature(_names(2), "discrete", 3),
    "lunarlander_oblique": Signature(_names(8), "discrete", 4),
    "mountaincar_continuous": Signature(_names(2), "continuous", 8),
    "lunarlander_continuous": Signature(_names(8), "continuous", 8),
    "battlefield": Signature(_names(34), "discrete", 21),
    "pandemic": Signature(_names(12), "discrete", 5),
    "tabular_classifier": Signature(_names(12), "classes", 4),
}
GRAMMARS = {name: load(grammar_path(name)) for name in SIGNATURES}


@settings(max_examples=150, deadline=None)
@given(name=st.sampled_from(sorted(SIGNATURES)),
       genotype=st.lists(st.integers(0, 39_999), min_size=1, max_size=400))
def test_valid_phenotypes_parse_and_typecheck(name: str, genotype: list[int]) -> None:
    mapping = GRAMMARS[name].map(genotype)
    if mapping is None:
        return
    tree = parse(mapping.phenotype, SIGNATURES[name])
    assert parse(to_text(tree), SIGNATURES[name]) == tree


@settings(max_examples=60, deadline=None)
@given(name=st.sampled_from(sorted(SIGNATURES)), seed=st.integers(0, 2**32 - 1))
def test_sampled_phenotypes_parse_and_typecheck(name: str, seed: int) -> None:
    import numpy as np

    text = GRAMMARS[name].sample(np.random.default_rng(seed))
    parse(text, SIGNATURES[name])
