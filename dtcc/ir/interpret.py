"""The reference semantics of the IR: which leaf fires for an observation.

Every emitted artefact (Python, C, the in-process closures) is tested against this module,
so it is written for obviousness, not speed. Arithmetic is IEEE-754 double precision with no
exceptions: division goes through ``semantics.div`` (``x / 0`` is ±inf or NaN, as in C), and
min/max through ``semantics.fmin``/``fmax`` (defined by a comparison, so the NaN choice is
the same in every target). Comparisons are Python's, which are IEEE's: any comparison with
NaN is false, so a NaN input takes the ``else`` branch, except ``!=``, which is true.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Protocol, SupportsFloat

from dtcc.errors import IRError
from dtcc.ir.nodes import BinOp, Call, Compare, Const, Expr, Leaf, Neg, Split, Tree, Var
from dtcc.ir.semantics import COMPARISONS, apply_call, arith

__all__ = ["Observation", "evaluate", "interpret", "test"]


class Observation(Protocol):
    """A sequence of numbers: a tuple or list of floats, or a 1-d numpy array.

    Spelled as a protocol because numpy arrays are not ``Sequence``s to the type checker,
    and the RL loop hands gymnasium's arrays straight to the interpreter.
    """

    def __len__(self) -> int: ...

    def __iter__(self) -> Iterator[SupportsFloat]: ...


def _read(values: Sequence[float], index: int) -> float:
    try:
        return values[index]
    except IndexError:
        raise IRError(
            f"the tree reads x[{index}] but the observation has {len(values)} values"
        ) from None


def _evaluate(expr: Expr, values: Sequence[float]) -> float:
    match expr:
        case Const(value=value):
            return value
        case Var(index=index):
            return _read(values, index)
        case Neg(operand=operand):
            return -_evaluate(operand, values)
        case BinOp(op=op, left=left, right=right):
            a = _evaluate(left, values)  # left operand first, as every target does
            b = _evaluate(right, values)
            try:
                return arith(op, a, b)
            except ValueError as exc:
                raise IRError(str(exc)) from None
        case Call(fn=fn, args=args):
            try:
                return apply_call(fn, [_evaluate(a, values) for a in args])
            except ValueError as exc:
                raise IRError(str(exc)) from None
        case _:
            raise IRError(f"not an expression node: {type(expr).__name__}")


def _test(compare: Compare, values: Sequence[float]) -> bool:
    a = _evaluate(compare.left, values)
    b = _evaluate(compare.right, values)
    found = COMPARISONS.get(compare.op)
    if found is None:
        raise IRError(f"unknown comparison operator {compare.op!r}")
    return bool(found.apply(a, b))


def _floats(observation: Observation) -> tuple[float, ...]:
    # Python floats, whatever came in: numpy scalars would warn instead of following div's
    # IEEE rules, and ints would make "/" exact where every target rounds.
    return tuple(float(v) for v in observation)


def evaluate(expr: Expr, observation: Observation) -> float:
    """The value of a real expression, ``x[i]`` being ``observation[i]``.

    Raises:
        IRError: If the expression reads past the end of ``observation``.
    """
    return _evaluate(expr, _floats(observation))


def test(compare: Compare, observation: Observation) -> bool:
    """The truth of a comparison (IEEE: false with a NaN operand, except for ``!=``)."""
    return _test(compare, _floats(observation))


test.__test__ = False  # type: ignore[attr-defined]  # not a pytest test when imported


def interpret(tree: Tree, observation: Observation) -> Leaf:
    """The leaf that fires for ``observation``: the decision every target must reproduce.

    A loop, not a recursion, so trees of any depth are fine.

    Raises:
        IRError: If a test reads past the end of ``observation``.
    """
    values = _floats(observation)
    node = tree
    while True:
        match node:
            case Leaf():
                return node
            case Split(test=compare, then=then, other=other):
                node = then if _test(compare, values) else other
            case _:
                raise IRError(f"not a tree node: {type(node).__name__}")
