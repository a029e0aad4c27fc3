"""``explain``: the path one observation takes, in the rule sheet's words, with counterfactuals.

For each test on the path and each input it reads, the counterfactual is the nearest double
of that input alone (the others kept) at which the test goes the other way, and what the
policy would then answer (the whole tree re-run, since later tests may change too). A
linear test is monotone in each input (rounding is monotone), so a binary search over the
doubles between the observed value and the enforced bound finds that exact boundary; the
result is checked by re-running the test, and a test for which no single input flips it
within the bounds says so.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from dtcc.emit.prose import describe, number
from dtcc.errors import DtccError
from dtcc.ir.interpret import test as holds_at
from dtcc.ir.text import compare_to_text
from dtcc.ir.walk import expr_vars
from dtcc.passes.floats import first_true, key, unkey
from dtcc.policy import Policy
from dtcc.review.subject import Step, Subject, paths, subject

__all__ = ["Counterfactual", "Explanation", "Reason", "explain"]


@dataclass(frozen=True)
class Counterfactual:
    """Had ``input`` been ``value`` (others unchanged), the test would flip; then ``answer``."""

    input: str
    observed: float
    value: float
    answer: str
    words: str


@dataclass(frozen=True)
class Reason:
    """One test on the path: its words as taken, the DSL text, and its counterfactuals."""

    words: str
    test: str
    holds: bool
    counterfactuals: tuple[Counterfactual, ...]


@dataclass(frozen=True)
class Explanation:
    """The whole path to the answer."""

    observation: tuple[float, ...]
    answer: str
    leaf: int
    path: tuple[Reason, ...]

    def to_json(self) -> dict[str, Any]:
        """Plain JSON data, what ``dtcc explain --json`` prints."""
        return asdict(self)


def explain(policy: Policy, observation: Sequence[float]) -> Explanation:
    """Explain the policy's answer to one raw observation.

    Raises:
        DtccError: the observation has the wrong length or is outside the enforced bounds.
    """
    view = subject(policy)
    obs = tuple(float(v) for v in observation)
    if len(obs) != len(view.names):
        raise DtccError("dtcc explain", f"expected {len(view.names)} values "
                                        f"({', '.join(view.names)}), got {len(obs)}")
    leaf = view.leaf(obs)
    steps = _path_of(view, leaf.id)
    reasons = tuple(_reason(view, step, obs) for step in steps)
    return Explanation(obs, view.answer(leaf.output), leaf.id, reasons)


def _path_of(view: Subject, leaf_id: int) -> tuple[Step, ...]:
    for leaf, steps in paths(view.program.tree, view.raw_tree):
        if leaf.id == leaf_id:
            return steps
    raise AssertionError("the leaf reached is not in the tree")


def _reason(view: Subject, step: Step, obs: tuple[float, ...]) -> Reason:
    phrase = describe(step.test, view.program, lambda s: s)
    words = phrase.yes if step.taken else phrase.no
    used = sorted(set(expr_vars(step.raw.left)) | set(expr_vars(step.raw.right)))
    found = []
    for index in used:
        flip = _flip(view, step, obs, index)
        if flip is not None:
            found.append(flip)
    names = [spec.name for spec in view.program.inputs]
    return Reason(words, compare_to_text(step.test, names), step.taken, tuple(found))


def _flip(view: Subject, step: Step, obs: tuple[float, ...], index: int) -> Counterfactual | None:
    """The nearest value of input ``index`` that flips the step's test, searched both ways."""
    best: float | None = None
    low, high = view.box[index]
    for end in (low, high):
        moved = _with(obs, index, end)
        if holds_at(step.raw, moved) == step.taken:
            continue
        start, stop = key(obs[index]), key(end)
        if start < stop:
            k = first_true(lambda k: holds_at(step.raw, _with(obs, index, unkey(k))) !=
                           step.taken, start, stop)
        else:
            k = -first_true(lambda k: holds_at(step.raw, _with(obs, index, unkey(-k))) !=
                            step.taken, -start, -stop)
        value = unkey(k)
        if holds_at(step.raw, _with(obs, index, value)) == step.taken:
            continue
        if best is None or abs(value - obs[index]) < abs(best - obs[index]):
            best = value
    if best is None:
        return None
    leaf = view.leaf(_with(obs, index, best))
    spec = view.program.inputs[index]
    unit = f" {spec.unit}" if spec.unit else ""
    way = "up" if best > obs[index] else "down"
    answer = view.answer(leaf.output)
    words = (f"had {spec.label or spec.name} moved {way} to {number(best)}{unit} ({best!r}) "
             f"from {number(obs[index])}{unit}, the answer would be {answer}")
    return Counterfactual(spec.name, obs[index], best, answer, words)


def _with(obs: tuple[float, ...], index: int, value: float) -> tuple[float, ...]:
    return obs[:index] + (value,) + obs[index + 1:]
