"""Every fast twin against its reference, through the one harness in ``tests/twins.py``."""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.ge.direct import DirectMapper
from dtcc.ge.genomap import DEFER, FlatMapper
from dtcc.ir.fastparse import fast_parse
from dtcc.ir.interpret import interpret
from dtcc.ir.parse import _run, parse
from dtcc.kinds.team.tree import FlatTree
from dtcc.rl.closure import compile_tree
from dtcc.rl.native.kernel import leaf_of
from dtcc.rl.native.lower import lower
from tests.twins import SHIPPED, mapped, observations

GRAMMARS = pytest.mark.parametrize(("name", "env", "length"), SHIPPED,
                                   ids=[g[0].removesuffix(".bnf") for g in SHIPPED])


@GRAMMARS
def test_the_fast_parser_builds_the_lark_parsers_tree(name: str, env: str, length: int) -> None:
    checked = 0
    for m in mapped(name, env, length):
        fast = fast_parse(m.phenotype, m.task.signature)
        assert fast is not None, m.phenotype  # every shipped grammar takes the fast path
        assert fast == _run(m.phenotype, m.task.signature, "policy")
        checked += 1
    assert checked >= 20


@GRAMMARS
def test_the_mappers_give_the_reference_phenotype_tree_and_arrays(name: str, env: str,
                                                                   length: int) -> None:
    items = list(mapped(name, env, length, max_wraps=0))
    direct = DirectMapper.of(items[0].grammar, items[0].task.signature)
    assert direct is not None  # every shipped grammar has the thesis' shape
    flat = FlatMapper.of(direct, 0)
    for m in items:
        built = direct(m.genotype, 0)
        assert built is not None and built[0] == m.phenotype
        tree = built[1] if built[1] is not None else parse(m.phenotype, m.task.signature)
        assert tree == parse(m.phenotype, m.task.signature)
        if flat is None:
            continue
        genome = flat(m.genotype)
        if genome is DEFER:
            continue
        low = lower(tree)
        arrays = (low.nodes, low.values, low.code, low.consts)
        assert all(np.array_equal(a, b) for a, b in zip(genome.arrays[:4], arrays, strict=True))


@GRAMMARS
def test_every_executor_sends_an_observation_to_the_interpreters_leaf(
        name: str, env: str, length: int) -> None:
    items = list(mapped(name, env, length, count=30))
    rows = observations(items[0].task)
    for m in items:
        tree = parse(m.phenotype, m.task.signature)
        closure = compile_tree(tree, m.task.n_inputs)
        low, stack = lower(tree), np.zeros(64)
        flat = FlatTree(tree)
        for row in rows:
            expected = interpret(tree, row).id
            x = np.array(row, dtype=np.float64)
            assert closure(row) == expected, (m.phenotype, row)
            assert leaf_of(low.root, low.nodes, low.values, low.code, low.consts, x,
                           stack) == expected, (m.phenotype, row)
            assert flat.leaf(row) == expected, (m.phenotype, row)
