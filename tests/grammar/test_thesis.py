"""The thesis grammars in grammars/: they load bare, match their tables, and map safely."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dtcc.grammar import Grammar, load
from dtcc.resources import grammar_path

# file -> (number of inputs, leaf outputs the phenotypes may hold)
THESIS = {
    "cartpole_orthogonal": (4, {"leaf"}),
    "cartpole_oblique": (4, {"leaf"}),
    "mountaincar_orthogonal": (2, {"leaf"}),
    "mountaincar_oblique": (2, {"leaf"}),
    "lunarlander_oblique": (8, {"leaf"}),
    "mountaincar_continuous": (2, {"leaf"}),
    "lunarlander_continuous": (8, {"leaf"}),
    "battlefield": (34, {"leaf"}),
    "pandemic": (12, {"leaf"}),
    "tabular_classifier": (12, {"action(0)", "action(1)", "action(2)", "action(3)"}),
}
GRAMMARS = {name: load(grammar_path(name)) for name in THESIS}
NONTERMINAL = re.compile(r"<[^<>|\s'\"#]+>")
TOKEN = re.compile(
    r"\s*(?:(?:if|then|else|leaf|lt|gt|dot)\b|action\(\d\)|x\[\d+\]|-?\d+(?:\.\d+)?"
    r"|==|<|>|[(),\[\]])"
)


def tokens(text: str) -> list[str]:
    out, pos = [], 0
    while pos < len(text):
        match = TOKEN.match(text, pos)
        assert match is not None, f"not policy DSL at {pos}: {text[pos:pos + 30]!r}"
        out.append(match.group().strip())
        pos = match.end()
    return out


def sample_many(grammar: Grammar, n: int = 40, seed: int = 0) -> list[str]:
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    return [grammar.sample(rng, max_depth=12) for _ in range(n)]


@pytest.mark.parametrize("name", THESIS)
def test_thesis_grammar_loads_without_bindings_and_cites_its_table(name: str) -> None:
    path = grammar_path(name)
    text = path.read_text(encoding="utf-8")
    assert re.search(r"Table [34567]\.\d", text)
    grammar = GRAMMARS[name]
    assert grammar.path == str(path)
    assert len(grammar.sha256) == 64
    assert not [w for w in grammar.warnings if "never used" in w.what]


@pytest.mark.parametrize("name", THESIS)
def test_phenotypes_are_policy_dsl_over_the_tasks_inputs(name: str) -> None:
    n_inputs, leaves = THESIS[name]
    for text in sample_many(GRAMMARS[name]):
        assert not NONTERMINAL.search(text)
        words = tokens(text)
        indices = [int(m) for m in re.findall(r"x\[(\d+)\]", text)]
        assert all(0 <= i < n_inputs for i in indices)
        outputs = {w for w in words if w == "leaf" or w.startswith("action(")}
        assert outputs <= leaves and outputs
        for body in re.findall(r"dot\(\[([^\]]*)\]\)", text):
            assert len(body.split(",")) == n_inputs


@pytest.mark.parametrize("name", THESIS)
def test_phenotypes_parse_with_the_policy_parser(name: str) -> None:
    from dtcc.ir import parse

    for text in sample_many(GRAMMARS[name], n=15, seed=1):
        parse(text)


@pytest.mark.parametrize(
    ("name", "rule", "n", "first", "last"),
    [
        ("cartpole_orthogonal", "const_x", 20, "-4.8", "4.7"),
        ("cartpole_orthogonal", "const_v", 20, "-5", "4.5"),
        ("cartpole_orthogonal", "const_theta", 84, "-0.418", "0.412"),
        ("cartpole_orthogonal", "const_omega", 168, "-0.836", "0.834"),
        ("cartpole_oblique", "const", 2000, "-1", "0.999"),
        ("mountaincar_orthogonal", "const_x", 36, "-1.2", "0.55"),
        ("mountaincar_orthogonal", "const_v", 28, "-0.07", "0.065"),
        ("mountaincar_oblique", "const", 2000, "-1", "0.999"),
        ("lunarlander_oblique", "const", 2001, "-1", "1"),
        ("mountaincar_continuous", "const_0", 19, "-1.2", "0.6"),
        ("mountaincar_continuous", "const_1", 15, "-0.07", "0.07"),
        ("lunarlander_continuous", "const", 2001, "-1", "1"),
        ("battlefield", "input_index", 34, "0", "33"),
        ("battlefield", "float", 9, "0.1", "0.9"),
        ("pandemic", "const_fine", 10, "0", "0.9"),
        ("pandemic", "const_coarse", 2, "0", "0.5"),
        ("tabular_classifier", "const", 101, "0", "1"),
        ("tabular_classifier", "var_index", 12, "0", "11"),
    ],
)
def test_constant_grids_match_the_tables(
    name: str, rule: str, n: int, first: str, last: str
) -> None:
    choices = GRAMMARS[name].rules[rule].choices
    assert len(choices) == n
    assert (choices[0].text(), choices[n - 1].text()) == (first, last)


def test_structure_of_the_orthogonal_cartpole_grammar() -> None:
    grammar = GRAMMARS["cartpole_orthogonal"]
    assert grammar.start == "start"
    assert [a.text() for a in grammar.rules["condition"].choices] == [
        "<comp_op>(x[0], <const_x>)", "<comp_op>(x[1], <const_v>)",
        "<comp_op>(x[2], <const_theta>)", "<comp_op>(x[3], <const_omega>)",
    ]
    assert [a.text() for a in grammar.rules["action"].choices] == ["leaf", "<if>"]
    # <start>, <if>, <condition> 0 -> x[0], <comp_op> 1 -> gt, <const_x> 3 -> -4.8 + 3 * 0.5
    mapped = grammar.map([0, 0, 0, 1, 3, 0, 0])
    assert mapped is not None
    assert mapped.phenotype == "if gt(x[0], -3.3) then leaf else leaf"
    assert mapped.used == 7


def test_tabular_classifier_ops_and_outputs() -> None:
    grammar = GRAMMARS["tabular_classifier"]
    assert [a.text() for a in grammar.rules["op"].choices] == ["<", ">", "=="]
    assert grammar.stats().expected_codons == pytest.approx(1 + 8.5 / 0.6)


@pytest.mark.parametrize("name", THESIS)
def test_statistics_are_sane(name: str) -> None:
    stats = GRAMMARS[name].stats()
    assert stats.rules == len(GRAMMARS[name].rules)
    assert stats.alternatives >= stats.rules
    assert 2 <= stats.min_depth <= 5
    assert stats.expected_codons >= stats.min_depth
    # every tree grammar of chapters 3-6 is a critical branching process (leaf | <if>)
    assert math.isinf(stats.expected_codons) == (name != "tabular_classifier")


codons = st.lists(st.integers(min_value=0, max_value=2**31), max_size=300)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(genotype=codons, wraps=st.integers(0, 2), name=st.sampled_from(sorted(THESIS)))
def test_mapping_never_raises_on_any_genotype(genotype: list[int], wraps: int, name: str) -> None:
    mapped = GRAMMARS[name].map(genotype, max_wraps=wraps)
    if mapped is not None:
        assert not NONTERMINAL.search(mapped.phenotype)
        assert mapped.used <= len(genotype) * (wraps + 1)
        assert mapped.wraps <= wraps


@pytest.mark.parametrize("name", THESIS)
def test_random_thesis_genotypes_of_length_1024_map(name: str) -> None:
    rng = np.random.default_rng(np.random.SeedSequence(99))
    results = [GRAMMARS[name].map(g) for g in rng.integers(0, 40_000, size=(200, 1024))]
    valid = [m for m in results if m is not None]
    assert len(valid) > 100
    assert all(m.used <= 1024 for m in valid)
