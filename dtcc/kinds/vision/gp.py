"""Strongly typed GP over the IR: the decision module of a pipeline (thesis section 5.2.2).

The individuals *are* typed IR trees (``Split``/``Compare``/``BinOp``/``Var``/``Const``/
``Leaf(Action)``), built and mutated through their constructors, so a tree never exists in
a form the interpreter, the passes or the emitters cannot read. The types are the thesis':

- a tree node is ``if(condition, then, else)`` or a leaf holding a fixed action;
- a condition is ``left < right`` or ``left > right`` over two expressions, at least one
  of which reads a variable (two constants would be a constant test);
- an expression is a variable, a constant (a multiple of 0.5 in [0, 92], so sums of
  coordinates and constants are exact doubles in every target) or ``e + e`` / ``e - e``.

Limits: at most ``max_depth`` (4) nested conditions; a condition is at most
``condition_depth`` (2) deep counting the comparison as level 0, so an operand is a
variable, a constant, or one ``+``/``-`` of two of them. Initialisation is ramped half and
half (depth drawn in 1..max_depth, full or grow). Variation is mutation only (p = 1): a
uniformly chosen condition or leaf is replaced, 50/50, by a new leaf or a new condition
(a condition replacing a condition keeps its children; one replacing a leaf gets two new
leaves), then conditions below ``max_depth`` are cut to leaves. Selection: tournament of
``tournament`` (10) and ``elites`` (1) best kept unchanged.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from dtcc.errors import DtccError
from dtcc.ir.jsonio import from_json, to_json
from dtcc.ir.nodes import (
    Action,
    ArithOp,
    BinOp,
    Compare,
    CompareOp,
    Const,
    Expr,
    Leaf,
    Split,
    Tree,
    Var,
)
from dtcc.ir.walk import expr_vars, number_leaves

__all__ = ["GPParams", "TreeGP", "random_tree"]

STATE_FORMAT = "dtcc.treegp/1"


@dataclass(frozen=True)
class GPParams:
    """The tree search's settings (Table 5.1 defaults)."""

    population: int = 50
    max_depth: int = 4
    condition_depth: int = 2
    tournament: int = 10
    elites: int = 1
    n_inputs: int = 4
    n_actions: int = 4
    constant_range: float = 92.0


def _terminal(rng: np.random.Generator, p: GPParams) -> Expr:
    if rng.random() < 0.5:
        return Var(int(rng.integers(p.n_inputs)))
    steps = int(2 * p.constant_range)
    return Const(float(rng.integers(0, steps + 1)) / 2.0)


def _expr(rng: np.random.Generator, p: GPParams, levels: int) -> Expr:
    """An expression of at most ``levels`` levels (1: a terminal)."""
    if levels <= 1 or rng.random() < 0.5:
        return _terminal(rng, p)
    op: ArithOp = "+" if rng.random() < 0.5 else "-"
    return BinOp(op, _expr(rng, p, levels - 1), _expr(rng, p, levels - 1))


def random_condition(rng: np.random.Generator, p: GPParams) -> Compare:
    """A comparison that reads at least one variable."""
    while True:
        op: CompareOp = "<" if rng.random() < 0.5 else ">"
        test = Compare(op, _expr(rng, p, p.condition_depth), _expr(rng, p, p.condition_depth))
        if any(True for _ in expr_vars(test.left)) or any(True for _ in expr_vars(test.right)):
            return test


def _leaf(rng: np.random.Generator, p: GPParams) -> Leaf:
    return Leaf(0, Action(int(rng.integers(p.n_actions))))


def _grow(rng: np.random.Generator, p: GPParams, depth: int, full: bool,
          root: bool = False) -> Tree:
    if depth == 0 or (not full and not root and rng.random() < 0.5):
        return _leaf(rng, p)
    test = random_condition(rng, p)
    return Split(test, _grow(rng, p, depth - 1, full), _grow(rng, p, depth - 1, full))


def random_tree(rng: np.random.Generator, p: GPParams, full: bool) -> Tree:
    """One initial tree: depth in 1..max_depth, full or grow, the root a condition."""
    depth = int(rng.integers(1, p.max_depth + 1))
    return number_leaves(_grow(rng, p, depth, full, root=True))


def _nodes(tree: Tree) -> list[tuple[int, ...]]:
    """Paths (0: then, 1: else) to every condition and leaf, in pre-order."""
    found: list[tuple[int, ...]] = []
    stack: list[tuple[Tree, tuple[int, ...]]] = [(tree, ())]
    while stack:
        node, path = stack.pop()
        found.append(path)
        if isinstance(node, Split):
            stack.append((node.other, (*path, 1)))
            stack.append((node.then, (*path, 0)))
    return found


def _replace(tree: Tree, path: tuple[int, ...], new: Tree) -> Tree:
    if not path:
        return new
    assert isinstance(tree, Split)
    if path[0] == 0:
        return Split(tree.test, _replace(tree.then, path[1:], new), tree.other)
    return Split(tree.test, tree.then, _replace(tree.other, path[1:], new))


def _at(tree: Tree, path: tuple[int, ...]) -> Tree:
    for step in path:
        assert isinstance(tree, Split)
        tree = tree.then if step == 0 else tree.other
    return tree


def _limit(tree: Tree, rng: np.random.Generator, p: GPParams, depth: int = 0) -> Tree:
    """Conditions deeper than ``max_depth`` become new leaves."""
    if not isinstance(tree, Split):
        return tree
    if depth >= p.max_depth:
        return _leaf(rng, p)
    return Split(tree.test, _limit(tree.then, rng, p, depth + 1),
                 _limit(tree.other, rng, p, depth + 1))


def mutate(tree: Tree, rng: np.random.Generator, p: GPParams) -> Tree:
    """The thesis' mutation (see the module docstring)."""
    paths = _nodes(tree)
    path = paths[int(rng.integers(len(paths)))]
    old = _at(tree, path)
    new: Tree
    if rng.random() < 0.5:
        new = _leaf(rng, p)
    elif isinstance(old, Split):
        new = Split(random_condition(rng, p), old.then, old.other)
    else:
        new = Split(random_condition(rng, p), _leaf(rng, p), _leaf(rng, p))
    return number_leaves(_limit(_replace(tree, path, new), rng, p))


class TreeGP:
    """The GP population as a Search: ask trees, tell scores, state as plain JSON."""

    def __init__(self, params: GPParams) -> None:
        self.params = params
        self.population: list[Tree] = []
        self.scores: list[float] | None = None

    def ask(self, rng: np.random.Generator) -> list[Tree]:
        """The initial population, or the next one bred from the told scores."""
        p = self.params
        if not self.population:
            self.population = [random_tree(rng, p, full=i % 2 == 0) for i in range(p.population)]
        elif self.scores is not None:
            self.population = self._breed(rng, self.scores)
        self.scores = None
        return list(self.population)

    def _breed(self, rng: np.random.Generator, scores: list[float]) -> list[Tree]:
        p, pop = self.params, self.population
        order = sorted(range(len(pop)), key=lambda i: (-scores[i], i))
        children = [pop[i] for i in order[:p.elites]]
        size = min(p.tournament, len(pop))
        while len(children) < p.population:
            entrants = rng.choice(len(pop), size=size, replace=False)
            winner = min(entrants.tolist(), key=lambda i: (-scores[i], i))
            children.append(mutate(pop[winner], rng, p))
        return children

    def tell(self, scores: list[float]) -> None:
        """Scores of the last ask's trees (higher is better)."""
        if len(scores) != len(self.population):
            raise ValueError("one score per tree")
        self.scores = [float(s) for s in scores]

    def state(self) -> dict[str, Any]:
        """The population (IR JSON) and its scores."""
        return {"format": STATE_FORMAT, "population": [to_json(t) for t in self.population],
                "scores": self.scores}

    @classmethod
    def from_state(cls, params: GPParams, state: Mapping[str, Any]) -> TreeGP:
        """Inverse of ``state``; a malformed state is one clear error."""
        if state.get("format") != STATE_FORMAT:
            raise DtccError("checkpoint.json", "corrupted checkpoint (tree GP state format)")
        gp = cls(params)
        try:
            gp.population = [from_json(t) for t in state["population"]]
            scores = state["scores"]
            gp.scores = None if scores is None else [float(s) for s in scores]
        except (KeyError, TypeError, ValueError) as exc:
            raise DtccError("checkpoint.json", f"corrupted checkpoint (tree GP: {exc})") \
                from None
        return gp
