"""``verify``: prove or refute "under these assumptions the policy answers like this".

Every leaf of the tree is one path; a leaf whose answer breaks the expectation is a
counterexample exactly when its path, the assumptions and the bounds can all hold at once.
Each test on the path (and each assumption) is turned into exact rational rows by the same
reasoning as the proven passes (``dtcc.passes.deadcode.learn``): a bare ``x op c`` test
exactly, a linear test with arithmetic widened by its worst rounding over the box, so the
rows contain every double the float test lets through. If the exact LP finds the rows
infeasible for every offending leaf, the property **holds** for every observation in the
box. A feasible path yields the LP's deepest point; it only becomes a **fails** verdict once
running the policy on that double observation confirms it. Tests the LP cannot read
(non-linear, or unbounded rounding) leave a path undecided; a search then looks for a
concrete counterexample, and without one the verdict is **unknown**: a proof is never
claimed without one. The search tries, in order, the vertices of the assumed region (the
box narrowed by the bare assumptions; 2^n corners, or a seeded 256 of them), points on and
one step beside every hyperplane of the tree's linear tests and the assumptions (projected
from the region's centre and each undecided path's), and ``search`` seeded samples, half
in the assumed region and half in the undecided paths' regions; ``tried`` counts each kind.

Before any path, the assumptions are checked against the box with the same exact LP: when
no observation in the box satisfies them all (``theta > 1`` where θ never exceeds 0.419,
or ``theta > 0.1`` with ``theta < 0.05``) the verdict is **vacuous**, never "holds": a
claim about no observation says nothing. An assumption that alone is empty in the box, or
true at every observation in it (its boundary lies outside the bounds, so it restricts
nothing), is listed in ``outside`` as ``"never"`` or ``"always"``.

Each path's proof has a time limit (``timeout``, :data:`PATH_SECONDS` by default); a path
that runs over it is undecided like a non-linear one, and counted in ``timed_out``. The
rows reach the LP in one canonical order, so the verdict, the counterexample and the JSON
are the same under any ``PYTHONHASHSEED``. A counterexample is reported only once the
interpreter, the emitted Python and the emitted C give the same answer there
(``confirm.confirmed``); a disagreement is an error, never a verdict.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from fractions import Fraction
from typing import Any, Literal

import numpy as np

from dtcc.emit.common import stage_code
from dtcc.ir.interpret import test as holds_at
from dtcc.ir.nodes import Compare, Const, Leaf
from dtcc.ir.walk import expr_vars
from dtcc.passes.deadcode import NEGATION, feasible, learn, tighten, witness
from dtcc.passes.exact_lp import Deadline, Timeout
from dtcc.passes.linear import Constraint, compare_form
from dtcc.policy import Policy
from dtcc.review.conditions import Expectation, parse_assumption, parse_expectation
from dtcc.review.confirm import confirmed
from dtcc.review.subject import Step, Subject, paths, subject, substitute

__all__ = ["PATH_SECONDS", "Verdict", "verify"]

Box = tuple[tuple[float, float], ...]
PATH_SECONDS = 5.0
"""Default time for the proof of one path (``dtcc verify --timeout``)."""


@dataclass(frozen=True)
class Verdict:
    """The outcome of ``verify``; ``to_json`` is what ``dtcc verify --json`` prints."""

    verdict: Literal["holds", "fails", "unknown", "vacuous"]
    paths: int
    counterexample: tuple[float, ...] | None = None
    leaf: int | None = None
    answer: str | None = None
    confirmed: dict[str, str | None] | None = None
    undecided: int = 0
    searched: int = 0
    box: Box = field(default=())
    timed_out: int = 0
    timeout: float | None = PATH_SECONDS
    bounds: str = "the enforced bounds"
    """Where ``box`` comes from: the task's enforced bounds, a table's training range, ..."""
    tried: dict[str, int] | None = None
    """Observations the search tried before "unknown": vertices, hyperplanes, samples."""
    outside: tuple[tuple[str, Literal["never", "always"]], ...] = ()
    """Assumptions that hold at no observation of the box, or at every one of them."""

    def to_json(self) -> dict[str, Any]:
        """Plain JSON data (infinite bounds as null)."""
        data = asdict(self)
        data["counterexample"] = None if self.counterexample is None else list(
            self.counterexample)
        data["outside"] = [{"assumption": text, "within_bounds": where}
                           for text, where in self.outside]
        data["box"] = [[_finite(lo), _finite(hi)] for lo, hi in self.box]
        return data


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def verify(policy: Policy, assume: Sequence[str], expect: str, *, search: int = 2000,
           seed: int = 0, confirm: bool = True,
           box: Sequence[tuple[float, float]] | None = None, scaled: bool = False,
           timeout: float | None = PATH_SECONDS,
           bounds: Mapping[str, tuple[float, float]] | None = None) -> Verdict:
    """Decide ``expect`` for every observation in the enforced box satisfying ``assume``.

    Args:
        policy: the policy (learned leaves are resolved to their recorded actions).
        assume: conditions over the raw inputs (policy DSL), all assumed at once.
        expect: ``NAME OP VALUE`` about the answer (see ``dtcc.review.conditions``).
        search: random observations the fallback search may try on undecided paths.
        seed: seed of that search.
        confirm: also run the emitted Python and C on a counterexample.
        box: bounds of the raw inputs to prove within (default: the task's enforced ones,
            a tabular policy's training range).
        scaled: the assumptions read the feature stage's outputs (min-max scaled inputs),
            not the raw observation.
        timeout: seconds the proof of one path may take (``None``: no limit); a path over
            it is undecided.
        bounds: bounds of named raw inputs replacing those of ``box`` (``--bound``).

    Raises:
        DtccError: an assumption or the expectation does not parse for this policy.
        Disagreement: the deployed forms answer differently at a counterexample.
    """
    view = subject(policy, box, bounds)
    conditions = [parse_assumption(text, view.program) for text in assume]
    if scaled:
        derived = stage_code(view.program).derived
        conditions = [Compare(c.op, substitute(c.left, derived), substitute(c.right, derived))
                      for c in conditions]
    expectation = parse_expectation(expect, view.program)
    outside = tuple(_outside(view.box, assume, conditions, timeout))
    assumed = view.box
    for test in conditions:
        assumed = tighten(assumed, test, test.op)
    leaves = list(paths(view.program.tree, view.raw_tree))
    regions: list[Box] = []
    if _empty(view.box, [(test, test.op) for test in conditions], timeout):
        return Verdict("vacuous", len(leaves), box=view.box, bounds=view.bounds,
                       timeout=timeout, outside=outside)
    undecided = timed_out = 0
    for leaf, steps in leaves:
        if expectation.holds(leaf):
            continue
        try:
            found = _path(view, assumed, steps, conditions, expectation, Deadline(timeout))
        except Timeout:
            undecided, timed_out = undecided + 1, timed_out + 1
            regions.append(_region(assumed, steps))
            continue
        if found is True:
            continue
        if found is not None:
            return _replace(_fails(view, found, len(leaves), confirm, timeout=timeout),
                                outside)
        undecided += 1
        regions.append(_region(assumed, steps))
    if not undecided:
        return Verdict("holds", len(leaves), box=view.box, bounds=view.bounds, timeout=timeout,
                       outside=outside)
    tried = {"vertices": 0, "hyperplanes": 0, "samples": 0}
    rng = np.random.default_rng(seed)
    for kind, obs in _search(view, conditions, assumed, regions, rng, search):
        tried[kind] += 1
        if _violates(view, obs, conditions, expectation):
            return _replace(_fails(view, obs, len(leaves), confirm, undecided,
                                   sum(tried.values()), timed_out, timeout), outside, tried)
    return Verdict("unknown", len(leaves), undecided=undecided, searched=sum(tried.values()),
                   box=view.box, bounds=view.bounds, timed_out=timed_out, timeout=timeout,
                   tried=tried, outside=outside)


def _replace(verdict: Verdict, outside: tuple[tuple[str, Literal["never", "always"]], ...],
             tried: dict[str, int] | None = None) -> Verdict:
    return replace(verdict, outside=outside, tried=tried)


def _region(assumed: Box, steps: Sequence[Step]) -> Box:
    """The assumed box narrowed by the bare tests on a path."""
    region = assumed
    for step in steps:
        region = tighten(region, step.raw, step.raw.op if step.taken else
                         NEGATION[step.raw.op])
    return region


def _empty(box: Box, tests: Sequence[tuple[Compare, str]], timeout: float | None) -> bool:
    """Whether no observation in ``box`` passes every ``test`` as ``op`` (proven, else False).

    The rows are what the float tests let through, widened by their rounding (``learn``),
    so an empty real region means no double observation either. A test reading no input
    is evaluated as at run time; a non-linear one restricts nothing here.
    """
    region = box
    for test, op in tests:
        region = tighten(region, test, op)
    if any(lo > hi for lo, hi in region):
        return True
    rows: list[Constraint] = []
    for test, op in tests:
        if not any(True for side in (test.left, test.right) for _ in expr_vars(side)):
            if holds_at(test, ()) != (op == test.op):
                return True
            continue
        rows += learn(test, op, region)
    try:
        return not feasible(rows, region, Deadline(timeout))
    except Timeout:
        return False


def _outside(box: Box, texts: Sequence[str], conditions: Sequence[Compare],
             timeout: float | None) -> Iterator[tuple[str, Literal["never", "always"]]]:
    """The assumptions whose boundary lies outside the box: empty in it, or all of it."""
    for text, test in zip(texts, conditions, strict=True):
        if _empty(box, [(test, test.op)], timeout):
            yield text, "never"
        elif _empty(box, [(test, NEGATION[test.op])], timeout):
            yield text, "always"


def _path(view: Subject, assumed: Box, steps: Sequence[Step], conditions: Sequence[Compare],
          expectation: Expectation, deadline: Deadline) -> tuple[float, ...] | Literal[True] | None:
    """One offending leaf: True when proven unreachable, a confirmed observation, or None.

    Raises:
        Timeout: the proof did not finish before ``deadline``.
    """
    region = _region(assumed, steps)
    given = [row for test in conditions for row in learn(test, test.op, region)]
    rows = _path_rows(steps, region)
    if rows is None or not feasible([*rows, *given], region, deadline):
        return True
    return _confirm_point(view, region, [*rows, *given], conditions, expectation, deadline)


def _path_rows(steps: Sequence[Step], box: Box) -> list[Constraint] | None:
    """The rows every observation reaching the leaf satisfies; None if it cannot be reached."""
    rows: list[Constraint] = []
    for step in steps:
        test = step.raw
        if not any(True for side in (test.left, test.right) for _ in expr_vars(side)):
            if holds_at(test, ()) != step.taken:
                return None
            continue
        rows += learn(test, test.op if step.taken else NEGATION[test.op], box)
    return rows


def _violates(view: Subject, obs: Sequence[float], conditions: Sequence[Compare],
              expectation: Expectation) -> bool:
    if not all(lo <= v <= hi for v, (lo, hi) in zip(obs, view.box, strict=True)):
        return False
    if not all(holds_at(test, obs) for test in conditions):
        return False
    return not expectation.holds(view.leaf(obs))


def _confirm_point(view: Subject, region: Box, rows: Sequence[Constraint],
                   conditions: Sequence[Compare], expectation: Expectation,
                   deadline: Deadline) -> tuple[float, ...] | None:
    """A double observation in the rows' region that really breaks the expectation."""
    point = witness(rows, region, deadline)
    if point is None:
        return None
    centre = _rounded(point, region)
    rng = np.random.default_rng(0)
    for obs in _around(centre, region, rng):
        if _violates(view, obs, conditions, expectation):
            return obs
    return None


def _rounded(point: dict[int, Fraction], box: Box) -> tuple[float, ...]:
    values = []
    for index, (lo, hi) in enumerate(box):
        value = float(point[index]) if index in point else 0.0
        values.append(min(max(value, lo), hi))
    return tuple(values)


def _around(centre: tuple[float, ...], box: Box, rng: np.random.Generator,
            count: int = 200) -> Iterator[tuple[float, ...]]:
    """The point, then Gaussian nudges at relative scales from 1e-15 to 1e-2."""
    yield centre
    base = np.asarray(centre)
    for k in range(count):
        scale = 10.0 ** (-15 + 13 * k / count)
        nudged = base + rng.normal(size=base.shape) * scale * np.maximum(np.abs(base), 1e-3)
        yield tuple(min(max(float(v), lo), hi) for v, (lo, hi) in zip(nudged, box, strict=True))


def _constants(view: Subject, conditions: Sequence[Compare]) -> list[float]:
    from dtcc.ir.walk import splits

    tests = [s.test for s in splits(view.raw_tree)] + list(conditions)
    found = {side.value for t in tests for side in (t.left, t.right) if isinstance(side, Const)}
    return sorted(found | {v for c in list(found) for v in (math.nextafter(c, math.inf),
                                                             math.nextafter(c, -math.inf))})


_CORE = 1e3
"""Uniform samples and centres use each bound clipped to ±1e3 (CartPole's ±3.4e38 is a
bound of the float32 space, not a range to spread samples over)."""
_VERTICES = 256
_NUDGES = (1e-15, 1e-12, 1e-9, 1e-6, 1e-3)


def _search(view: Subject, conditions: Sequence[Compare], assumed: Box, regions: Sequence[Box],
            rng: np.random.Generator, count: int) -> Iterator[tuple[str, tuple[float, ...]]]:
    """The observations the search tries, each tagged with its kind (in a fixed order)."""
    if not any(lo > hi for lo, hi in assumed):
        for obs in _vertices(assumed, rng):
            yield "vertices", obs
    centres = [_centre(box) for box in (assumed, *regions) if not any(lo > hi for lo, hi in box)]
    for obs in _beside(view, conditions, centres):
        yield "hyperplanes", obs
    pool = [0.0, -0.0, *_constants(view, conditions)]
    boxes = [b for b in (assumed, *regions) if not any(lo > hi for lo, hi in b)] or [view.box]
    for k in range(count):
        box = boxes[0] if k % 2 == 0 or len(boxes) == 1 else boxes[1 + (k // 2) % (len(boxes) - 1)]
        yield "samples", tuple(_sample(lo, hi, pool, rng) for lo, hi in box)


def _vertices(box: Box, rng: np.random.Generator) -> Iterator[tuple[float, ...]]:
    """Every corner of ``box``, or a seeded ``_VERTICES`` of them past eight inputs."""
    n = len(box)
    if n <= 8:
        codes: Sequence[int] = range(2 ** n)
    else:
        codes = sorted({int(rng.integers(0, 2 ** min(n, 62))) for _ in range(_VERTICES)})
    for code in codes:
        yield tuple(float(hi if code >> i & 1 else lo) for i, (lo, hi) in enumerate(box))


def _core(lo: float, hi: float) -> tuple[float, float]:
    """``[lo, hi]`` clipped to ±``_CORE`` when that leaves something, else a span at its end."""
    a, b = max(lo, -_CORE), min(hi, _CORE)
    if a <= b:
        return a, b
    return (lo, min(hi, lo + abs(lo))) if lo > 0 else (max(lo, hi - abs(hi)), hi)


def _centre(box: Box) -> tuple[float, ...]:
    return tuple((a + b) / 2 for a, b in (_core(lo, hi) for lo, hi in box))


def _sample(lo: float, hi: float, pool: Sequence[float], rng: np.random.Generator) -> float:
    """Thresholds ± 1 ulp and zeros, uniform in the core of the bounds, or log-spread."""
    roll = rng.random()
    if roll < 0.3:
        value = float(rng.choice(pool))
    elif roll < 0.7:
        a, b = _core(lo, hi)
        value = float(rng.uniform(a, b))
    else:
        value = float(rng.normal() * 10.0 ** rng.uniform(-3, 3))
    return min(max(value, lo), hi)


def _beside(view: Subject, conditions: Sequence[Compare],
            centres: Sequence[tuple[float, ...]]) -> Iterator[tuple[float, ...]]:
    """Points on every hyperplane ``w·x + c = 0`` (projected centres) and just off it."""
    from dtcc.ir.walk import splits

    planes: list[tuple[np.ndarray, float]] = []
    seen: set[tuple[tuple[int, float], ...]] = set()
    for test in [s.test for s in splits(view.raw_tree)] + list(conditions):
        found = compare_form(test)
        if found is None or found[0].is_constant:
            continue
        key = tuple((i, float(w)) for i, w in found[0].coeffs) + ((-1, float(found[0].const)),)
        if key in seen:
            continue
        seen.add(key)
        w = np.zeros(len(view.box))
        for i, weight in found[0].coeffs:
            if i < len(w):
                w[i] = float(weight)
        if np.all(np.isfinite(w)) and np.any(w):
            planes.append((w, float(found[0].const)))
    for w, const in planes:
        norm = float(np.dot(w, w))
        unit = w / math.sqrt(norm)
        for centre in centres:
            base = np.asarray(centre)
            on = base - (float(np.dot(w, base)) + const) / norm * w
            if not np.all(np.isfinite(on)):
                continue
            scale = max(float(np.max(np.abs(on))), 1e-3)
            yield _clip(on, view.box)
            for step in _NUDGES:
                for sign in (1.0, -1.0):
                    yield _clip(on + sign * step * scale * unit, view.box)
            for j in np.flatnonzero(w).tolist():
                for toward in (math.inf, -math.inf):
                    moved = on.copy()
                    moved[j] = math.nextafter(float(on[j]), toward)
                    yield _clip(moved, view.box)


def _clip(point: np.ndarray, box: Box) -> tuple[float, ...]:
    return tuple(min(max(float(v), lo), hi) for v, (lo, hi) in zip(point, box, strict=True))


def _fails(view: Subject, obs: tuple[float, ...], n_paths: int, confirm: bool,
           undecided: int = 0, searched: int = 0, timed_out: int = 0,
           timeout: float | None = PATH_SECONDS) -> Verdict:
    """The verdict for a counterexample, once the deployed forms agree on it (if asked)."""
    leaf: Leaf = view.leaf(obs)
    checked = confirmed(view.policy, obs) if confirm else None
    return Verdict("fails", n_paths, obs, leaf.id, view.answer(leaf.output), checked,
                   undecided, searched, view.box, timed_out, timeout, view.bounds)
