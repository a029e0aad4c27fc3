"""The policy as a reviewer's tools see it: tests over the raw observation, and sound bounds.

A policy's tree reads the feature stage's outputs; a reviewer speaks about the raw
observation ("pole angle θ > 0.1"). Substituting each feature's IR expression (the one
every emitter prints) into the tests gives a tree over the raw inputs that computes exactly
the same doubles in the same order, so reasoning about it is reasoning about the deployed
code. The box is the task's *enforced* bounds (``TaskSpec.enforced``), never the
observation space's, which gymnasium does not keep.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

from dtcc.emit import resolve
from dtcc.emit.common import stage_code
from dtcc.errors import DtccError
from dtcc.ir.execute import features
from dtcc.ir.interpret import interpret
from dtcc.ir.nodes import (
    Action,
    BinOp,
    Call,
    Compare,
    Expr,
    Leaf,
    Neg,
    Output,
    Slot,
    Split,
    Tree,
    Value,
    Var,
)
from dtcc.ir.program import Program
from dtcc.policy import Policy

__all__ = ["Step", "Subject", "paths", "subject", "substitute"]

Box = tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class Subject:
    """A resolved policy, its tree over raw inputs, and the bounds proofs may use."""

    policy: Policy
    program: Program
    raw_tree: Tree
    box: Box
    bounds: str = "the enforced bounds"
    """Where ``box`` comes from, in the words a verdict uses ("within ...")."""

    @property
    def names(self) -> tuple[str, ...]:
        """The raw inputs' names, in observation order."""
        return tuple(spec.name for spec in self.program.inputs)

    def leaf(self, observation: Sequence[float]) -> Leaf:
        """The leaf the deployed policy reaches for a raw observation."""
        return interpret(self.program.tree, features(self.program, observation))

    def answer(self, output: Output) -> str:
        """What a leaf output means to a reader: the action's name, a class, a value."""
        outputs = self.program.outputs
        match output:
            case Action(k=k):
                return outputs.names[k] if k < len(outputs.names) else str(k)
            case Slot(k=k):
                row = outputs.table[k]
                return ", ".join(f"{name} = {value!r}" for name, value in
                                 zip(outputs.names, row, strict=False))
            case Value(v=v):
                return repr(v)
            case _:
                return repr(output)


def subject(policy: Policy, box: Sequence[tuple[float, float]] | None = None,
            given: Mapping[str, tuple[float, float]] | None = None) -> Subject:
    """The review view of ``policy``; ``box`` defaults to the task's enforced bounds.

    ``given`` replaces the bounds of the inputs it names (``dtcc verify --bound``).

    Raises:
        DtccError: the policy cannot be resolved (a learned leaf without an action), its
            feature stage cannot be emitted, or ``given`` names an unknown input or has
            ``low > high``.
    """
    program = resolve(policy)
    derived = stage_code(program).derived
    raw = _substitute_tree(program.tree, derived)
    words = "the given bounds"
    if box is None:
        box = _enforced(policy)
        words = _WORDS.get(policy.program.task_kind, "the enforced bounds")
    if len(box) != len(program.inputs):
        raise DtccError("review", f"{len(box)} bounds for {len(program.inputs)} inputs")
    found = [(float(lo), float(hi)) for lo, hi in box]
    if given:
        names = [spec.name for spec in program.inputs]
        for name, (lo, hi) in given.items():
            if name not in names:
                raise DtccError("--bound", f"{name!r} is not an input ({', '.join(names)})")
            if not float(lo) <= float(hi):
                raise DtccError("--bound", f"{name}: low {lo!r} is above high {hi!r}")
            found[names.index(name)] = (float(lo), float(hi))
        words = f"the bounds given with --bound ({', '.join(given)}) and otherwise {words}"
    return Subject(policy, program, raw, tuple(found), words)


_WORDS = {"tabular": "the training data's range", "pettingzoo": "the stage's ranges",
          "atari": "the stage's ranges"}
"""How each kind's default bounds are named in a verdict."""


def _enforced(policy: Policy) -> Box:
    """A gymnasium task's enforced bounds; elsewhere the bounds the policy declares.

    A team agent's inputs are the battlefield features (each in [0, 1]) and a pipeline's
    the kernels' coordinates (in [0, 91]): the stage guarantees those ranges, so proofs may
    rely on them. A tabular policy declares each column's range over its training rows
    (the min-max scaling reads it): proofs and counterexamples stay within the data seen,
    and a verdict says so; a reviewer who needs wider bounds gives them (``--bound``). A
    declared bound that is not finite stays open.
    """
    if policy.program.task_kind != "gymnasium":
        return tuple((s.low, s.high) if policy.program.task_kind in _DECLARED else
                     (-math.inf, math.inf) for s in policy.program.inputs)
    from dtcc.rl.scoring import policy_task

    return policy_task(policy, "dtcc review").enforced


_DECLARED = ("pettingzoo", "atari", "tabular")
"""Task kinds whose declared input bounds a proof may use: a feature stage's outputs,
bounded by construction, and a table's training range."""


def _substitute_tree(tree: Tree, derived: Sequence[Expr | None]) -> Tree:
    match tree:
        case Leaf():
            return tree
        case Split(test=test, then=then, other=other):
            raw = Compare(test.op, substitute(test.left, derived),
                          substitute(test.right, derived))
            return Split(raw, _substitute_tree(then, derived), _substitute_tree(other, derived))
        case _:
            raise TypeError(f"not a tree node: {type(tree).__name__}")


def substitute(expr: Expr, derived: Sequence[Expr | None]) -> Expr:
    """``expr`` with every tree input replaced by its expression over the raw inputs."""
    match expr:
        case Var(index=index):
            found = derived[index] if index < len(derived) else None
            return expr if found is None else found
        case Neg(operand=operand):
            return Neg(substitute(operand, derived))
        case BinOp(op=op, left=left, right=right):
            return BinOp(op, substitute(left, derived), substitute(right, derived))
        case Call(fn=fn, args=args):
            return Call(fn, tuple(substitute(a, derived) for a in args))
        case _:
            return expr


@dataclass(frozen=True)
class Step:
    """One split on a path: its test over the feature inputs, over raw inputs, the branch."""

    test: Compare
    raw: Compare
    taken: bool


def paths(program_tree: Tree, raw_tree: Tree) -> Iterator[tuple[Leaf, tuple[Step, ...]]]:
    """Every leaf with the steps that lead to it, both trees walked in step."""
    stack: list[tuple[Tree, Tree, tuple[Step, ...]]] = [(program_tree, raw_tree, ())]
    while stack:
        node, raw, steps = stack.pop()
        match node, raw:
            case Leaf(), _:
                yield node, steps
            case Split(test=test, then=then, other=other), Split(test=rtest, then=rthen,
                                                                 other=rother):
                stack.append((other, rother, (*steps, Step(test, rtest, False))))
                stack.append((then, rthen, (*steps, Step(test, rtest, True))))
            case _:
                raise TypeError("the trees do not have the same shape")
