"""Direct genotype → IR gives exactly what mapping to text and parsing the text gives."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dtcc.errors import DtccError
from dtcc.ge.direct import DirectMapper
from dtcc.grammar import Grammar, load, loads
from dtcc.ir.limits import MAX_SPLIT_DEPTH, DepthError
from dtcc.ir.nodes import Tree
from dtcc.ir.parse import parse
from dtcc.ir.program import Signature
from dtcc.resources import grammar_path
from dtcc.tasks import get_task
from tests.ge.genotypes import random_and_mutated

GRAMMARS = [
    ("cartpole_orthogonal.bnf", "CartPole-v1"),
    ("cartpole_oblique.bnf", "CartPole-v1"),
    ("mountaincar_orthogonal.bnf", "MountainCar-v0"),
    ("mountaincar_oblique.bnf", "MountainCar-v0"),
    ("mountaincar_continuous.bnf", "MountainCarContinuous-v0"),
    ("lunarlander_oblique.bnf", "LunarLander-v3"),
    ("lunarlander_continuous.bnf", "LunarLanderContinuous-v3"),
]


def _reference(grammar: Grammar, signature: Signature, genotype: np.ndarray,
               max_wraps: int) -> tuple[str, Tree | None] | None:
    """The text path: map to text, parse it (a too-deep tree is None, as in the workers)."""
    mapping = grammar.map(genotype, max_wraps=max_wraps)
    if mapping is None:
        return None
    try:
        return mapping.phenotype, parse(mapping.phenotype, signature)
    except DepthError:
        return mapping.phenotype, None


@pytest.mark.parametrize(("name", "env"), GRAMMARS)
def test_same_text_and_tree_as_the_text_path(name: str, env: str) -> None:
    task = get_task(env)
    grammar = load(grammar_path(name), bindings={"n_inputs": task.n_inputs,
                                                 "n_actions": task.n_actions})
    direct = DirectMapper.of(grammar, task.signature)
    assert direct is not None  # every shipped tree grammar has the thesis' shape
    rng = np.random.default_rng(11)
    built = 0
    for genotype in random_and_mutated(grammar, rng):
        for wraps in (0, 2):
            got = direct(genotype, wraps)
            reference = _reference(grammar, task.signature, genotype, wraps)
            assert got == reference
            if got is not None and got[1] is not None:
                assert reference is not None and hash(got[1]) == hash(reference[1])
                built += 1
    assert built >= 60


def test_a_tree_nested_too_deep_is_left_to_the_text_path() -> None:
    grammar = load(grammar_path("cartpole_orthogonal.bnf"))
    signature = get_task("CartPole-v1").signature
    direct = DirectMapper.of(grammar, signature)
    assert direct is not None
    # <start> <if> <condition> <comp_op> <const_x>, then `<action> ::= <if>` and the same
    # four choices, MAX_SPLIT_DEPTH times; the zeros after pick `leaf` for every open branch.
    deep = np.array([0] * 5 + [1, 0, 0, 0, 0] * MAX_SPLIT_DEPTH + [0] * (MAX_SPLIT_DEPTH + 2))
    got = direct(deep)
    assert got is not None and got[1] is None
    with pytest.raises(DepthError):
        parse(got[0], signature)


SIGNATURE = Signature(("a", "b"), "discrete", 2)


@pytest.mark.parametrize("text", [
    "<t> ::= if <c> then <t> else <t> | action(0) | <t> <t>\n<c> ::= a < 1\n",  # two trees
    "<t> ::= (<t>) | leaf\n",                                # a parenthesised tree
    "<t> ::= if <c> then <t> else <t> | leaf\n<c> ::= a < <k>\n<k> ::= RANGE(0, 1, 0.5)\n",
    # the one of the thesis' shape: a grid is fine in a test rule
    "<t> ::= if(<c>) then <t> else <t> | leaf\n<c> ::= a < 1\n",  # no space after if
    "<t> ::= if <c> then <t> else <t> | leaf | if <c> then <t> else <t> else leaf\n"
    "<c> ::= a < 1\n",                                       # not a split's shape
])
def test_other_shapes_keep_the_text_path(text: str) -> None:
    grammar = loads(text)
    direct = DirectMapper.of(grammar, SIGNATURE)
    shaped = text.startswith("<t> ::= if <c> then <t> else <t> | leaf\n<c> ::= a < <k>")
    assert (direct is not None) == shaped


def test_a_test_the_dsl_rejects_gives_the_text_and_no_tree() -> None:
    grammar = loads("<t> ::= if <c> then <t> else <t> | leaf\n<c> ::= a < 1 | nope < 1\n")
    direct = DirectMapper.of(grammar, SIGNATURE)
    assert direct is not None
    got = direct([0, 1, 1, 1])  # if nope < 1 then leaf else leaf
    assert got == ("if nope < 1 then leaf else leaf", None)
    with pytest.raises(DtccError):
        parse(got[0], SIGNATURE)
    ok = direct([0, 0, 1, 1])
    assert ok is not None and ok[1] == parse(ok[0], SIGNATURE)


def test_shipped_examples_use_it(tmp_path: Path) -> None:
    """The discrete run kind's mapper takes the direct path for the quick CartPole config."""
    from dtcc.config import load as load_config
    from dtcc.kinds.episodic import Mapper
    from dtcc.kinds.workspace import grammar_for, task_for

    config = load_config(Path("examples/quick/cartpole.toml"))
    task = task_for(config)
    mapper = Mapper(grammar_for(config, task), 0, task.signature)
    assert mapper.direct is not None
    mapped = mapper(np.array(grammar_for(config, task).sample_genotype(
        np.random.default_rng(0), 12)))
    assert mapped is not None and mapped.tree == parse(mapped.phenotype, task.signature)
