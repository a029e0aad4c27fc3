"""The compiled genotype walk gives exactly ``lower`` of the direct mapper's tree."""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.ge.direct import DirectMapper
from dtcc.ge.genomap import DEFER, FlatGenome, FlatMapper
from dtcc.grammar import Grammar, load, loads
from dtcc.ir.limits import MAX_SPLIT_DEPTH
from dtcc.resources import grammar_path
from dtcc.rl.fitness import fixed_actions
from dtcc.rl.native.lower import lower
from dtcc.tasks import get_task
from tests.ge.genotypes import random_and_mutated

NATIVE_GRAMMARS = [
    ("cartpole_orthogonal.bnf", "CartPole-v1"),
    ("cartpole_oblique.bnf", "CartPole-v1"),
    ("mountaincar_orthogonal.bnf", "MountainCar-v0"),
    ("mountaincar_oblique.bnf", "MountainCar-v0"),
    ("mountaincar_continuous.bnf", "MountainCarContinuous-v0"),
]


def _mappers(name: str, env: str) -> tuple[Grammar, DirectMapper, int, bool]:
    task = get_task(env)
    grammar = load(grammar_path(name), bindings={"n_inputs": task.n_inputs,
                                                 "n_actions": task.n_actions})
    direct = DirectMapper.of(grammar, task.signature)
    assert direct is not None
    return grammar, direct, task.n_actions, task.output_kind == "continuous"


def _genotypes(grammar: Grammar, rng: np.random.Generator) -> list[np.ndarray]:
    return random_and_mutated(grammar, rng, (1, 8, 64, 300, 1024), 20, 30)


def _same(flat: FlatGenome, direct_tree: object, n_actions: int, slots: bool) -> None:
    low = lower(direct_tree)  # type: ignore[arg-type]
    nodes, values, code, consts, meta = flat.arrays
    np.testing.assert_array_equal(nodes, low.nodes)
    assert values.tobytes() == low.values.tobytes()  # bit for bit
    np.testing.assert_array_equal(code, low.code)
    assert consts.tobytes() == low.consts.tobytes()
    assert meta.tolist() == [low.root, low.stack]
    assert (flat.forced(n_actions, slots).tolist()
            == fixed_actions(direct_tree, n_actions, -1, slots))  # type: ignore[arg-type]
    for array in flat.arrays:
        assert array.flags.c_contiguous


@pytest.mark.parametrize(("name", "env"), NATIVE_GRAMMARS)
def test_arrays_are_the_lowered_direct_tree(name: str, env: str) -> None:
    grammar, direct, n_actions, slots = _mappers(name, env)
    rng = np.random.default_rng(5)
    compared = {0: 0, 2: 0}
    for wraps in (0, 2):
        flat_mapper = FlatMapper.of(direct, wraps)
        assert flat_mapper is not None
        for genotype in _genotypes(grammar, rng):
            got = flat_mapper(genotype)
            reference = direct(genotype, wraps)
            if reference is None:
                assert got is None
            elif reference[1] is None:
                assert got is DEFER
            else:
                assert isinstance(got, FlatGenome)
                _same(got, reference[1], n_actions, slots)
                compared[wraps] += 1
    assert min(compared.values()) >= 80


def test_a_tree_nested_too_deep_is_deferred() -> None:
    grammar, direct, _, _ = _mappers("cartpole_orthogonal.bnf", "CartPole-v1")
    flat_mapper = FlatMapper.of(direct, 0)
    assert flat_mapper is not None
    # As tests/ge/test_direct.py: `<action> ::= <if>` MAX_SPLIT_DEPTH times, then leaves.
    deep = np.array([0] * 5 + [1, 0, 0, 0, 0] * MAX_SPLIT_DEPTH + [0] * (MAX_SPLIT_DEPTH + 2))
    assert direct(deep)[1] is None  # type: ignore[index]
    assert flat_mapper(deep) is DEFER


def test_a_test_the_dsl_does_not_read_is_deferred() -> None:
    text = "<s> ::= if <c> then <s> else <s> | leaf\n<c> ::= x[0] < 1 | x[0] <\n"
    task = get_task("CartPole-v1")
    direct = DirectMapper.of(loads(text), task.signature)
    assert direct is not None
    flat_mapper = FlatMapper.of(direct, 0)
    assert flat_mapper is not None
    good, bad = np.array([0, 0, 1, 1]), np.array([0, 1, 1, 1])
    assert isinstance(flat_mapper(good), FlatGenome)
    assert direct(bad) is not None and direct(bad)[1] is None  # type: ignore[index]
    assert flat_mapper(bad) is DEFER


def test_a_grammar_whose_test_rule_derives_further_has_no_flat_mapper() -> None:
    text = "<s> ::= if <c> then <s> else <s> | leaf\n<c> ::= <e> < 1\n<e> ::= x[0] | <e> + 1\n"
    direct = DirectMapper.of(loads(text), get_task("CartPole-v1").signature)
    assert direct is not None
    assert FlatMapper.of(direct, 0) is None


MIXED = """<s> ::= if <c> then <s> else <s> | leaf | action(1)
<c> ::= x[<i>] * <k> < x[<i>] | abs(x[<i>]) - <k> >= min(x[<i>], <k>)
      | lt(dot([<k>, <k>, <k>, <k>]), <k>) | <op>(x[<i>], <k>)
<op> ::= lt | gt
<i> ::= 0 | 1 | 2 | 3
<k> ::= RANGE(-1, 1, 0.25)
"""


def test_bytecode_linear_and_simple_tests_mix_as_lower_lays_them_out() -> None:
    """Code positions, constant positions and ``const`` arguments shift test after test."""
    task = get_task("CartPole-v1")
    grammar = loads(MIXED)
    direct = DirectMapper.of(grammar, task.signature)
    assert direct is not None
    flat_mapper = FlatMapper.of(direct, 1)
    assert flat_mapper is not None
    rng = np.random.default_rng(3)
    kinds: set[int] = set()
    fixed = 0
    for genotype in _genotypes(grammar, rng):
        got, reference = flat_mapper(genotype), direct(genotype, 1)
        if reference is None or reference[1] is None:
            assert got is (None if reference is None else DEFER)
            continue
        assert isinstance(got, FlatGenome)
        _same(got, reference[1], 2, False)
        kinds.update(got.arrays[0][:, 0].tolist())
        fixed += 1 in got.forced(2, False).tolist()
    assert kinds == {0, 1, 2} and fixed > 0


def test_a_native_runs_mapper_goes_flat_and_spells_the_text_on_demand() -> None:
    from dtcc.kinds.episodic import Job, Mapper

    grammar, direct, _, _ = _mappers("cartpole_orthogonal.bnf", "CartPole-v1")
    mapper = Mapper(grammar, 0, get_task("CartPole-v1").signature, flat=True)
    rng = np.random.default_rng(9)
    flat = 0
    for genotype in _genotypes(grammar, rng):
        mapped, reference = mapper(genotype), direct(genotype)
        assert (mapped is None) == (reference is None)
        if mapped is None or reference is None:
            continue
        if mapped.flat is not None:
            job = Job.of(mapped, np.random.SeedSequence(0))
            assert job.flat is mapped.flat and job.phenotype is None and job.tree is None
            genotype[:] = 0  # the text comes from the genotype as it was mapped
            flat += 1
        assert mapped.phenotype == reference[0]
    assert flat >= 100
