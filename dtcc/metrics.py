"""Interpretability and size figures of a decision tree: complexity M (thesis eq. 3.4) and more.

``M = -0.2 + 0.2·l + 0.5·n_o + 3.4·n_nao + 4.5·n_naoc`` is computed on the whole tree read
as one formula ``if(test, then, else)``:

- operands are constants, variables and each leaf's output (counted once, whatever its kind);
- operations are the arithmetic ``+ - * /``, unary minus (``Neg``), the calls ``abs``,
  ``min``, ``max``, every comparison and every if-then-else;
- ``l`` = operands + operations, ``n_o`` = operations;
- ``n_nao`` counts the non-arithmetic operations: comparisons, if-then-else and the calls
  (``abs``/``min``/``max`` are not arithmetic in the sense of [149], which lists only the four
  basic operations as arithmetic);
- ``n_naoc`` counts the non-arithmetic operations directly composed with another one (their
  parent or one of their children is non-arithmetic). In a tree every split's if-then-else
  holds a comparison, so every split contributes two composed non-arithmetic operations.

``dot`` arrives here already lowered to ``w0*x[0] + … + wn-1*x[n-1]``, so it counts expanded
(n multiplications, n−1 additions), as the thesis does. A lone leaf is a single operand:
``M = -0.2 + 0.2 = 0``, the thesis' "a model that is simply a constant has M = 0".

Reproduced published values (see ``tests/test_metrics.py``): an orthogonal split costs exactly
17.8, so the thesis' orthogonal trees (CartPole 35.6 = 2 splits, MountainCar 106.8 = 6 splits,
MountainCarContinuous 17.8 = 1 split, the simplified DDT of [129] 53.4 = 3 splits) and the
one-split oblique CartPole tree over 4 inputs (24.1) come out exactly. Chapter 4's oblique
LunarLanderContinuous tree (Table 4.5, 94.7; five 8-weight splits, six leaves, section 4.4.2)
comes out at 156.5 with these rules; 94.7 is what one gets counting each dot product as ONE
arithmetic operation on two operands (w, x) and each 2-component continuous leaf as two
operands, a reading CartPole's 24.1 rules out, so chapter 4 counted differently. The
chapter-3 LunarLander (86.9, 118.9) and oblique MountainCar (46.8) trees are only in figures
that the text does not carry; the DDT of [129] (89.2) is 0.2 (one operand) above five
orthogonal splits. ``tests/test_metrics.py`` pins each of these readings.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypedDict

from dtcc.ir import walk
from dtcc.ir.nodes import BinOp, Call, Compare, Const, Expr, Leaf, Neg, Split, Tree, Var

__all__ = ["Counts", "Summary", "complexity", "counts", "depth", "inputs_used", "leaves",
           "splits", "summary"]

_Node = Tree | Compare | Expr


@dataclass(frozen=True, slots=True)
class Counts:
    """The four quantities eq. 3.4 weighs: operands, operations, non-arithmetic, composed."""

    operands: int
    operations: int
    non_arithmetic: int
    composed: int

    @property
    def m(self) -> float:
        """Complexity M of eq. 3.4, rounded to 10 decimals to hide binary noise of the weights."""
        length = self.operands + self.operations
        value = (-0.2 + 0.2 * length + 0.5 * self.operations + 3.4 * self.non_arithmetic
                 + 4.5 * self.composed)
        return round(value, 10)


class Summary(TypedDict):
    """The figures ``dtcc inspect`` and the policy artefact report."""

    complexity_M: float
    depth: int
    splits: int
    leaves: int
    inputs_used: list[int]


def _children(node: _Node) -> tuple[_Node, ...]:
    """The formula children of a node (a leaf's output is the leaf itself, an operand)."""
    match node:
        case Split(test=test, then=then, other=other):
            return (test, then, other)
        case Compare(left=left, right=right):
            return (left, right)
        case BinOp(left=left, right=right):
            return (left, right)
        case Neg(operand=operand):
            return (operand,)
        case Call(args=args):
            return args
        case Leaf() | Const() | Var():
            return ()
        case _:
            raise TypeError(f"not an IR node: {type(node).__name__}")


def _kind(node: _Node) -> str:
    """``operand``, ``arith`` (+ - * / and unary minus) or ``nao`` (non-arithmetic operation)."""
    match node:
        case Leaf() | Const() | Var():
            return "operand"
        case BinOp() | Neg():
            return "arith"
        case Split() | Compare() | Call():
            return "nao"
        case _:
            raise TypeError(f"not an IR node: {type(node).__name__}")


def counts(node: _Node) -> Counts:
    """Count operands and operations of a tree, a condition or an expression, iteratively.

    Iterative because evolved trees may nest hundreds of splits.
    """
    operands = operations = nao = composed = 0
    stack: list[tuple[_Node, bool]] = [(node, False)]
    while stack:
        current, parent_nao = stack.pop()
        kind = _kind(current)
        children = _children(current)
        if kind == "operand":
            operands += 1
            continue
        operations += 1
        if kind == "nao":
            nao += 1
            if parent_nao or any(_kind(child) == "nao" for child in children):
                composed += 1
        stack.extend((child, kind == "nao") for child in children)
    return Counts(operands, operations, nao, composed)


def complexity(tree: Tree) -> float:
    """Complexity of interpretability M (thesis eq. 3.4) of the whole tree; lower is better."""
    return counts(tree).m


def depth(tree: Tree) -> int:
    """Splits on the longest root-to-leaf path (a lone leaf has depth 0)."""
    return walk.depth(tree)


def splits(tree: Tree) -> int:
    """Number of split nodes."""
    return len(walk.splits(tree))


def leaves(tree: Tree) -> int:
    """Number of leaves."""
    return len(walk.leaves(tree))


def inputs_used(tree: Tree) -> list[int]:
    """Sorted indices of the inputs some split reads (what a deployment must still measure)."""
    return sorted(walk.tree_vars(tree))


def summary(tree: Tree) -> Summary:
    """All figures at once, with the key names the policy artefact uses."""
    return Summary(
        complexity_M=complexity(tree),
        depth=depth(tree),
        splits=splits(tree),
        leaves=leaves(tree),
        inputs_used=inputs_used(tree),
    )
