"""The typed tree GP: every tree it makes or mutates is a well-typed IR tree within limits."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.ir import interpret
from dtcc.ir.nodes import Action, BinOp, Compare, Const, Expr, Split, Tree
from dtcc.ir.program import Signature
from dtcc.ir.typecheck import typecheck
from dtcc.ir.walk import depth, expr_vars, leaves, splits
from dtcc.kinds.vision.gp import GPParams, TreeGP, mutate, random_tree

P = GPParams(population=12, tournament=4, n_inputs=4, n_actions=4)


def _expr_depth(e: Expr) -> int:
    return 1 + max(_expr_depth(e.left), _expr_depth(e.right)) if isinstance(e, BinOp) else 1


def _check(tree: Tree, p: GPParams = P) -> None:
    typecheck(tree, Signature(tuple(f"x{i}" for i in range(p.n_inputs)), "discrete",
                              p.n_actions))
    assert depth(tree) <= p.max_depth
    assert [leaf.id for leaf in leaves(tree)] == list(range(len(leaves(tree))))
    for split in splits(tree):
        test: Compare = split.test
        assert test.op in ("<", ">")
        assert max(_expr_depth(test.left), _expr_depth(test.right)) <= p.condition_depth
        assert list(expr_vars(test.left)) or list(expr_vars(test.right))
        for side in (test.left, test.right):
            for node in (side, *(getattr(side, "left", None), getattr(side, "right", None))):
                if isinstance(node, Const):
                    assert 0.0 <= node.value <= 92.0 and (2 * node.value).is_integer()
                if isinstance(node, BinOp):
                    assert node.op in ("+", "-")
    for leaf in leaves(tree):
        assert isinstance(leaf.output, Action) and leaf.output.k < p.n_actions


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2 ** 32 - 1), st.booleans(), st.integers(0, 30))
def test_random_and_mutated_trees_respect_every_limit(seed: int, full: bool,
                                                      mutations: int) -> None:
    rng = np.random.default_rng(seed)
    tree = random_tree(rng, P, full)
    assert isinstance(tree, Split)
    _check(tree)
    for _ in range(mutations):
        tree = mutate(tree, rng, P)
        _check(tree)
    interpret(tree, [10.0, 20.0, 30.0, 40.0])


def test_mutation_that_replaces_a_condition_keeps_its_children() -> None:
    rng = np.random.default_rng(3)
    tree = random_tree(rng, GPParams(max_depth=2), full=True)
    kept = 0
    for _ in range(200):
        child = mutate(tree, rng, P)
        assert isinstance(tree, Split)
        if isinstance(child, Split) and child.test != tree.test \
                and (child.then, child.other) == (tree.then, tree.other):
            kept += 1
    assert kept > 0


def test_full_init_reaches_the_drawn_depth_and_half_the_population_is_full() -> None:
    gp = TreeGP(P)
    population = gp.ask(np.random.default_rng(0))
    assert len(population) == P.population
    for tree in population[::2]:  # full trees: every leaf at the same depth
        assert len(leaves(tree)) == 2 ** depth(tree)


def test_tournament_elitism_and_state_round_trip() -> None:
    gp = TreeGP(P)
    first = gp.ask(np.random.default_rng(0))
    scores = [float(i) for i in range(len(first))]
    gp.tell(scores)
    again = TreeGP.from_state(P, gp.state())
    second = gp.ask(np.random.default_rng(1))
    assert second[0] == first[-1]  # the one elite, unchanged
    assert again.ask(np.random.default_rng(1)) == second  # resumed == uninterrupted
    for tree in second:
        _check(tree)
