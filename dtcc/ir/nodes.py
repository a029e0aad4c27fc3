"""The typed intermediate representation every stage of dtcc agrees on.

Nodes are frozen, slotted dataclasses: structural equality and hashing come for free, so
trees can key caches and be compared in tests. Invariants are checked at construction, so a
malformed tree cannot exist downstream of the parser.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, Literal, TypeAlias

from dtcc.errors import IRError

__all__ = [
    "ARITH_OPS",
    "COMPARE_OPS",
    "FUNCTIONS",
    "Action",
    "BinOp",
    "Call",
    "Compare",
    "Const",
    "Expr",
    "Leaf",
    "Learned",
    "Neg",
    "Output",
    "Slot",
    "Split",
    "Tree",
    "Value",
    "Var",
    "checked_leaf",
    "checked_split",
]

ArithOp: TypeAlias = Literal["+", "-", "*", "/"]
CompareOp: TypeAlias = Literal["<", "<=", ">", ">=", "==", "!="]
FunctionName: TypeAlias = Literal["abs", "min", "max"]

ARITH_OPS: Final = ("+", "-", "*", "/")
COMPARE_OPS: Final = ("<", "<=", ">", ">=", "==", "!=")
FUNCTIONS: Final = {"abs": 1, "min": 2, "max": 2}


def _check_int(value: object, what: str, minimum: int = 0) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise IRError(f"{what} must be an integer >= {minimum}, got {value!r}")


# --- expressions (type real) ---------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Const:
    """A real constant; stored as a Python float so every target prints the same double."""

    value: float

    def __post_init__(self) -> None:
        if isinstance(self.value, bool) or not isinstance(self.value, int | float):
            raise IRError(f"constant must be a number, got {self.value!r}")
        if not math.isfinite(self.value):
            raise IRError(f"constant must be finite, got {self.value!r}")
        object.__setattr__(self, "value", float(self.value))


@dataclass(frozen=True, slots=True)
class Var:
    """The input (after the feature stage) at position ``index``."""

    index: int

    def __post_init__(self) -> None:
        _check_int(self.index, "variable index")


@dataclass(frozen=True, slots=True)
class BinOp:
    """Arithmetic on two reals, evaluated left operand first in every target."""

    op: ArithOp
    left: Expr
    right: Expr

    def __post_init__(self) -> None:
        if self.op not in ARITH_OPS:
            raise IRError(f"unknown arithmetic operator {self.op!r}")
        _check_expr(self.left)
        _check_expr(self.right)


@dataclass(frozen=True, slots=True)
class Neg:
    """Unary minus of an expression (a signed literal is a ``Const``, not a ``Neg``)."""

    operand: Expr

    def __post_init__(self) -> None:
        _check_expr(self.operand)


@dataclass(frozen=True, slots=True)
class Call:
    """A call of one of the few functions grammars may need: ``abs``, ``min``, ``max``."""

    fn: FunctionName
    args: tuple[Expr, ...]

    def __post_init__(self) -> None:
        arity = FUNCTIONS.get(self.fn)
        if arity is None:
            raise IRError(f"unknown function {self.fn!r}")
        if not isinstance(self.args, tuple) or len(self.args) != arity:
            raise IRError(f"{self.fn} takes {arity} argument(s)")
        for arg in self.args:
            _check_expr(arg)


Expr: TypeAlias = Const | Var | BinOp | Neg | Call
_EXPR_TYPES: Final = (Const, Var, BinOp, Neg, Call)


def _check_expr(node: object) -> None:
    if not isinstance(node, _EXPR_TYPES):
        raise IRError(f"expected a real expression, got {type(node).__name__}")


# --- conditions (type bool) ---------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Compare:
    """A test on two reals; false whenever either side is NaN (IEEE), so NaN goes ``else``.

    ``!=`` is the one exception IEEE makes (NaN != x is true); dtcc keeps IEEE semantics in
    every target so the interpreter and the emitted code agree bit for bit.
    """

    op: CompareOp
    left: Expr
    right: Expr

    def __post_init__(self) -> None:
        if self.op not in COMPARE_OPS:
            raise IRError(f"unknown comparison operator {self.op!r}")
        _check_expr(self.left)
        _check_expr(self.right)


# --- leaf outputs --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Learned:
    """The leaf's action is learned by Q-learning; resolved to ``Action`` after training."""


@dataclass(frozen=True, slots=True)
class Action:
    """A fixed discrete action or class label."""

    k: int

    def __post_init__(self) -> None:
        _check_int(self.k, "action")


@dataclass(frozen=True, slots=True)
class Slot:
    """An index into an evolved continuous action table (thesis chapter 4)."""

    k: int

    def __post_init__(self) -> None:
        _check_int(self.k, "slot")


@dataclass(frozen=True, slots=True)
class Value:
    """A regression output."""

    v: float

    def __post_init__(self) -> None:
        if isinstance(self.v, bool) or not isinstance(self.v, int | float):
            raise IRError(f"value must be a number, got {self.v!r}")
        if not math.isfinite(self.v):
            raise IRError(f"value must be finite, got {self.v!r}")
        object.__setattr__(self, "v", float(self.v))


Output: TypeAlias = Learned | Action | Slot | Value
_OUTPUT_TYPES: Final = (Learned, Action, Slot, Value)


# --- trees ---------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Leaf:
    """A leaf; ``id`` is its pre-order index among leaves and keys Q-tables and coverage."""

    id: int
    output: Output

    def __post_init__(self) -> None:
        _check_int(self.id, "leaf id")
        if not isinstance(self.output, _OUTPUT_TYPES):
            raise IRError(f"leaf output must be an output node, got {type(self.output).__name__}")


@dataclass(frozen=True, slots=True)
class Split:
    """``if test then then else other``."""

    test: Compare
    then: Tree
    other: Tree

    def __post_init__(self) -> None:
        if not isinstance(self.test, Compare):
            raise IRError(f"split test must be a comparison, got {type(self.test).__name__}")
        for child in (self.then, self.other):
            if not isinstance(child, Leaf | Split):
                raise IRError(f"split branch must be a tree, got {type(child).__name__}")


Tree: TypeAlias = Leaf | Split


_NEW: Final = object.__new__
_SET: Final = object.__setattr__


def checked_split(test: Compare, then: Tree, other: Tree) -> Split:
    """``Split(test, then, other)`` for parts the caller already holds as checked nodes.

    Equal (and hashing equal) to the dataclass call, without ``__post_init__``'s checks,
    which cost as much as the rest of building a tree when ``dtcc.ge.direct`` assembles
    ~50 splits per individual, thousands of individuals a generation.
    """
    node = _NEW(Split)
    _SET(node, "test", test)
    _SET(node, "then", then)
    _SET(node, "other", other)
    return node  # type: ignore[no-any-return]


def checked_leaf(leaf_id: int, output: Output) -> Leaf:
    """``Leaf(leaf_id, output)`` for a non-negative int id and a checked output node."""
    node = _NEW(Leaf)
    _SET(node, "id", leaf_id)
    _SET(node, "output", output)
    return node  # type: ignore[no-any-return]
