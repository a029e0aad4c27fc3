"""What a reviewer writes: ``--assume`` conditions on the raw observation, ``--expect`` outputs.

An assumption is a condition of the policy DSL over the task's input names or ``x[i]``
(``theta > 0.1``, ``x[0] + x[1] < 1``), parsed by the same Lark grammar as the policies,
never evaluated as code; the parser sees it inside a one-split tree, so its complaints are
told about the text the user typed (column, ``^``), never about that wrapping. An
expectation is ``NAME OP VALUE`` about the policy's answer: ``action == push_right`` or
``action != 0`` for discrete actions and classes (``class`` is a synonym), ``force > 0`` for
a continuous component, ``value <= 2.5`` for a regression.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

from dtcc.errors import DtccError, IRError
from dtcc.ir.nodes import Action, Compare, Leaf, Slot, Split, Tree, Value
from dtcc.ir.parse import parse
from dtcc.ir.program import Program, Signature
from dtcc.ir.semantics import COMPARISONS

__all__ = ["Expectation", "parse_assumption", "parse_expectation"]

_EXPECT = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(==|!=|<=|>=|<|>)\s*(\S+)\s*$")
_LABELS = ("action", "class", "label", "output")
_WRAP = ("if ", " then action(0) else action(1)")
"""What an assumption is parsed inside: the policy grammar's one place for a condition."""
_KEYWORDS = re.compile(r"\b(if|then|else)\b")
_LOCATION = re.compile(r"^(\d+):(\d+)$")


def parse_assumption(text: str, program: Program) -> Compare:
    """One ``--assume`` condition as an IR test over the raw inputs.

    Raises:
        DtccError: the text is not one condition over the task's inputs.
    """
    names = tuple(spec.name for spec in program.inputs)
    if _KEYWORDS.search(text):
        raise DtccError("--assume", f"{text!r}: write one condition, e.g. 'theta > 0.1', "
                                    "without if/then/else")
    try:
        tree = parse(_WRAP[0] + text + _WRAP[1], Signature(names, "discrete", 2))
    except IRError as exc:
        raise _told_about(text, exc) from None
    if not isinstance(tree, Split) or _answer(tree.then) != 0 or _answer(tree.other) != 1:
        raise DtccError("--assume", f"{text!r} is not one condition")
    return tree.test


def _answer(tree: Tree) -> int | None:
    """The action of a leaf that names one (the wrapping's two leaves), else None."""
    if isinstance(tree, Leaf) and isinstance(tree.output, Action):
        return tree.output.k
    return None


def _told_about(text: str, exc: IRError) -> DtccError:
    """The parser's complaint about the wrapped text, as one about ``text`` itself.

    A position past ``text`` is in the wrapping: the condition ended too early, so what
    the parser found there is "the end", and a ``then`` it expected means the condition
    could have ended.
    """
    what = exc.what.rsplit(' near "', 1)[0].replace("'then'", "the end")
    found = _LOCATION.match(exc.where)
    if found is None:
        return DtccError("--assume", f"{text!r}: {what}")
    wrapped = _WRAP[0] + text + _WRAP[1]
    line_start = 0
    for _ in range(int(found.group(1)) - 1):
        line_start = wrapped.index("\n", line_start) + 1
    at = line_start + int(found.group(2)) - 1 - len(_WRAP[0])
    if at >= len(text):
        at = len(text)
        what = re.sub(r", found '[^']*'$", ", found the end", what)
    flat = text.translate(str.maketrans("\n\r\t", "   "))
    return DtccError("--assume", f'{text!r}: column {at + 1}: {what} near '
                                 f'"{flat[:at]}^{flat[at:]}"')


@dataclass(frozen=True)
class Expectation:
    """A property of the policy's answer, decided per leaf (a leaf's answer is fixed)."""

    text: str
    holds: Callable[[Leaf], bool]


def parse_expectation(text: str, program: Program) -> Expectation:
    """``--expect`` as a predicate on leaves.

    Raises:
        DtccError: the text is not ``NAME OP VALUE`` for this program's outputs.
    """
    found = _EXPECT.match(text)
    if found is None:
        raise DtccError("--expect", f"{text!r}: write NAME OP VALUE, e.g. 'action == 1'")
    name, op, value = found.groups()
    outputs = program.outputs
    compare = COMPARISONS[op].apply
    if outputs.kind in ("discrete", "classes"):
        if name not in _LABELS or op not in ("==", "!="):
            raise DtccError("--expect", f"{text!r}: a {outputs.kind} policy is checked with "
                                        "'action == NAME' or 'action != NAME'")
        k = _label(value, outputs.names, text)
        return Expectation(text, lambda leaf: isinstance(leaf.output, Action)
                           and bool(compare(leaf.output.k, k)))
    number = _number(value, text)
    if outputs.kind == "regression":
        if name not in ("value", "output"):
            raise DtccError("--expect", f"{text!r}: a regression is checked with 'value OP N'")
        return Expectation(text, lambda leaf: isinstance(leaf.output, Value)
                           and bool(compare(leaf.output.v, number)))
    if name not in outputs.names:
        raise DtccError("--expect", f"{text!r}: the action components are "
                                    f"{', '.join(outputs.names)}")
    column = outputs.names.index(name)
    return Expectation(text, lambda leaf: isinstance(leaf.output, Slot)
                       and bool(compare(outputs.table[leaf.output.k][column], number)))


def _label(value: str, names: tuple[str, ...], text: str) -> int:
    if value in names:
        return names.index(value)
    if value.isdigit() and (not names or int(value) < len(names)):
        return int(value)
    raise DtccError("--expect", f"{text!r}: {value!r} is none of {', '.join(names)}")


def _number(value: str, text: str) -> float:
    try:
        return float(value)
    except ValueError:
        raise DtccError("--expect", f"{text!r}: {value!r} is not a number") from None
