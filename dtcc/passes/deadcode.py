"""Proof-based dead-branch removal: drop a branch only when it provably cannot be taken.

A split whose test is always true (or always false) given the tests on the path to it and
the task's input bounds is replaced by the branch that is always taken. Proofs are exact:

- tests whose linear form reads one variable use interval reasoning with open and closed
  ends (``x < c`` false means ``x >= c``, so ``x < -1`` then ``x < -1`` is proven true);
- other linear tests use exact linear programming over the rationals (``exact_lp``: a
  rational simplex whose every answer is checked — a point substituted back, an
  infeasibility certified by multipliers — with Fourier–Motzkin behind it); strict
  inequalities are handled exactly with a slack variable ``t``: a system with strict rows
  ``a·x < b`` is feasible iff ``max t`` subject to ``a·x + t <= b`` is > 0. Each proof has
  a time limit (``timeout``); one that runs over it decides nothing;
- non-linear tests (calls, products of variables, division by a variable) are left alone
  and say nothing to the tests below them.

Contract (what "provably" means): the pruned tree decides exactly as the original, in
IEEE-754 doubles, for every observation of finite numbers inside ``bounds`` (closed
intervals, ±inf meaning unbounded; inputs without a bound are unbounded). The caller passes
only bounds the environment really enforces (``TaskSpec.enforced``). Reasoning is over the
reals, and the float evaluation is tied to it by a margin:

- a bare test of one input against a constant (``x[i] < c``) has no rounding: its float
  value *is* its real value, so it is decided and learned from exactly;
- a linear test with arithmetic (``0.3*x[0] + 0.2*x[1] < 0.5``) is decided only when the
  real value of ``left - right`` keeps a distance from 0 larger than the worst rounding of
  the float evaluation over the box (``floats.rounding_error``, which also rules out
  overflow); a path learns the test widened by that margin. A test reading an unbounded
  input through a rounded operation has no margin, so it is neither decided nor learned
  from;
- NaN and ±inf observations are outside the contract (a NaN takes ``else`` everywhere).

A test that reads no input (``0.1 + 0.2 > 0.3``, ``1/0 > 1``) is evaluated with the
reference interpreter, so it is decided exactly as at run time. With ``bounds=None`` only
the path's own tests constrain the inputs.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from fractions import Fraction
from typing import TypeAlias

from dtcc.errors import IRError
from dtcc.ir.interpret import test as evaluate_test
from dtcc.ir.nodes import Compare, Const, Leaf, Split, Tree, Var
from dtcc.ir.walk import expr_vars, number_leaves
from dtcc.passes.exact_lp import Deadline, Feasible, Row, Timeout, deepest, solve
from dtcc.passes.floats import rounding_error
from dtcc.passes.linear import Constraint, Linear, compare_form

__all__ = ["NEGATION", "PROOF_SECONDS", "Timeout", "canonical", "deadcode", "decide",
           "feasible", "holds_region", "learn", "tighten", "witness"]

Box: TypeAlias = tuple[tuple[float, float], ...]
Alternatives: TypeAlias = tuple[tuple[Constraint, ...], ...]
_MAX_LP_ROWS = 64  # beyond this a proof is not attempted
PROOF_SECONDS = 2.0
"""Default time for one proof (one split of ``deadcode``): past it the split is kept."""
NEGATION = {"<": ">=", "<=": ">", ">": "<=", ">=": "<", "==": "!=", "!=": "=="}


def deadcode(tree: Tree, bounds: Sequence[tuple[float, float]] | None = None,
             timeout: float | None = PROOF_SECONDS) -> Tree:
    """Remove the branches that provably cannot be taken; leaf ids are renumbered.

    Args:
        tree: the tree to prune.
        bounds: ``(low, high)`` per input, ``±inf`` allowed; inputs past the end are free.
        timeout: seconds one split's proof may take (``None``: no limit); a split whose
            proof runs over it is kept as it is.

    Returns:
        A tree that decides as ``tree`` on every observation the module contract covers.

    Raises:
        IRError: a bound is NaN or has ``low > high``.
    """
    box = _check_bounds(bounds)
    return number_leaves(_prune(tree, (), box, timeout))


def _check_bounds(bounds: Sequence[tuple[float, float]] | None) -> Box:
    box: list[tuple[float, float]] = []
    for index, (low, high) in enumerate(bounds or ()):
        low, high = float(low), float(high)
        if math.isnan(low) or math.isnan(high) or low > high:
            raise IRError(f"input {index}: bad bounds ({low}, {high})", "deadcode")
        box.append((low, high))
    return tuple(box)


def _prune(node: Tree, path: tuple[Constraint, ...], box: Box, timeout: float | None) -> Tree:
    match node:
        case Leaf():
            return node
        case Split(test=test, then=then, other=other):
            verdict = decide(test, path, box, timeout)
            if verdict is True:
                return _prune(then, path, box, timeout)
            if verdict is False:
                return _prune(other, path, box, timeout)
            then_box, other_box = tighten(box, test, test.op), tighten(box, test, NEGATION[test.op])
            then_path = path + learn(test, test.op, then_box)
            other_path = path + learn(test, NEGATION[test.op], other_box)
            return Split(test, _prune(then, then_path, then_box, timeout),
                         _prune(other, other_path, other_box, timeout))
        case _:
            raise TypeError(f"not a tree node: {type(node).__name__}")


def tighten(box: Box, test: Compare, op: str) -> Box:
    """``box`` narrowed by a bare ``x[i] op c`` that holds (closed ends: a superset).

    Every observation on that side of the test lies in the narrower box, so rounding
    margins computed over it hold there; other tests leave the box as it is.
    """
    match test:
        case Compare(left=Var(index=i), right=Const(value=c)):
            pass
        case Compare(left=Const(value=c), right=Var(index=i)):
            op = _MIRROR[op]
        case _:
            return box
    if op == "!=":
        return box
    wide = box + ((-math.inf, math.inf),) * (i + 1 - len(box))
    low, high = wide[i]
    if op in ("<", "<=", "=="):
        high = min(high, c)
    if op in (">", ">=", "=="):
        low = max(low, c)
    return wide[:i] + ((low, high),) + wide[i + 1:]


_MIRROR = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}


def _shift(form: Linear, amount: Fraction) -> Linear:
    return Linear(form.coeffs, form.const + amount)


def _float_form(test: Compare, box: Box) -> tuple[Linear, Fraction] | None:
    """``left - right`` over the reals and the margin its float value keeps within.

    ``None`` for a non-linear test, or one whose rounding cannot be bounded on ``box`` (a
    rounded operation on an unbounded input, or a possible overflow).
    """
    found = compare_form(test)
    if found is None:
        return None
    left, right = rounding_error(test.left, box), rounding_error(test.right, box)
    if left is None or right is None:
        return None
    return found[0], left + right


def holds_region(op: str, form: Linear, margin: Fraction) -> Alternatives:
    """Rows (a disjunction of conjunctions) outside which the float test ``op`` is true.

    The float test compares ``d = fl(left) - fl(right)`` with 0 exactly, and ``|d - f| <=
    margin`` where ``f`` is the real ``form``; the float test is surely true wherever ``f``
    keeps ``margin`` away from failing it, so it can only fail where one of these holds.
    """
    up, down = _shift(form, margin), _shift(form, -margin)
    neg = Fraction(-1)
    match op:
        case "<":
            return ((Constraint(up.scale(neg), "<="),),)  # f + m >= 0
        case "<=":
            return ((Constraint(up.scale(neg), "<"),),)  # f + m > 0
        case ">":
            return ((Constraint(down, "<="),),)  # f - m <= 0
        case ">=":
            return ((Constraint(down, "<"),),)  # f - m < 0
        case "==":
            if margin:
                return ((),)  # never proven true with a margin
            return ((Constraint(form, "<"),), (Constraint(form.scale(neg), "<"),))
        case "!=":
            return ((Constraint(down, "<="), Constraint(up.scale(neg), "<=")),)  # |f| <= m
        case _:
            raise ValueError(f"unknown comparison operator {op!r}")


def learn(test: Compare, op: str, box: Box) -> tuple[Constraint, ...]:
    """What the path learns over the reals when the float ``test`` evaluates like ``op``.

    A float ``d op 0`` puts the real ``f`` within ``margin`` of it: ``d < 0`` gives
    ``f < margin``. Nothing is learned from a disjunction (``!=``) or an unbounded test.
    """
    found = _float_form(test, box)
    if found is None or found[0].is_constant:
        return ()
    form, margin = found
    neg = Fraction(-1)
    match op:
        case "<" | "<=":
            return (Constraint(_shift(form, -margin), op),)
        case ">" | ">=":
            return (Constraint(_shift(form, margin).scale(neg), "<" if op == ">" else "<="),)
        case "==":
            if not margin:
                return (Constraint(form, "=="),)
            return (Constraint(_shift(form, -margin), "<="),
                    Constraint(_shift(form, margin).scale(neg), "<="))
        case _:
            return ()


def decide(test: Compare, path: tuple[Constraint, ...], box: Box,
           timeout: float | None = PROOF_SECONDS) -> bool | None:
    """True / False when the float test is proven constant on the path, else None.

    A proof that runs past ``timeout`` seconds decides nothing (the test stays).
    """
    if not any(True for side in (test.left, test.right) for _ in expr_vars(side)):
        return evaluate_test(test, ())  # no input read: run time computes exactly this
    found = _float_form(test, box)
    if found is None:
        return None
    form, margin = found
    deadline = Deadline(timeout)
    try:
        if not any(_feasible(path, alt, box, deadline)
                   for alt in holds_region(test.op, form, margin)):
            return True
        negated = NEGATION[test.op]
        if not any(_feasible(path, alt, box, deadline)
                   for alt in holds_region(negated, form, margin)):
            return False
    except Timeout:
        return None
    return None


def _feasible(path: tuple[Constraint, ...], extra: tuple[Constraint, ...], box: Box,
              deadline: Deadline) -> bool:
    """Whether path ∧ extra ∧ bounds has a real solution (True when the question is too big).

    Raises:
        Timeout: the exact LP did not answer before the deadline.
    """
    candidates = _relevant(path, extra)
    for row in candidates:
        if row.form.is_constant and not _holds(row.rel, row.form.const):
            return False
    rows = canonical(row for row in candidates if not row.form.is_constant)
    used = tuple(sorted({i for row in rows for i, _ in row.form.coeffs}))
    local = tuple(box[i] if i < len(box) else (-math.inf, math.inf) for i in used)
    key = (rows, used, local)
    known = _ANSWERS.get(key)
    if known is None:
        known = _solve(rows, used, local, deadline)  # a Timeout is not remembered
        if len(_ANSWERS) >= _CACHE_SIZE:
            _ANSWERS.clear()
        _ANSWERS[key] = known
    return known


def canonical(rows: Iterable[Constraint]) -> tuple[Constraint, ...]:
    """The distinct rows in one fixed order (by relation, coefficients, constant).

    Sets of rows hash their relation strings, whose order changes with ``PYTHONHASHSEED``;
    the LP's answer (which vertex, which point) depends on the row order, so proofs and
    counterexamples are computed from this order only.
    """
    return tuple(sorted(set(rows), key=lambda r: (r.rel, r.form.coeffs, r.form.const)))


def _holds(rel: str, value: Fraction) -> bool:
    return value < 0 if rel == "<" else value <= 0 if rel == "<=" else value == 0


def _relevant(path: tuple[Constraint, ...], extra: tuple[Constraint, ...]) -> list[Constraint]:
    """The query rows plus the path rows connected to them through shared variables."""
    chosen = list(extra)
    seen = {i for row in extra for i, _ in row.form.coeffs}
    rest = list(path)
    grown = True
    while grown:
        grown = False
        for row in list(rest):
            names = {i for i, _ in row.form.coeffs}
            if names & seen:
                chosen.append(row)
                seen |= names
                rest.remove(row)
                grown = True
    return chosen


_CACHE_SIZE = 8192
_ANSWERS: dict[tuple[tuple[Constraint, ...], tuple[int, ...], Box], bool] = {}


def _solve(rows: tuple[Constraint, ...], used: tuple[int, ...], local: Box,
           deadline: Deadline) -> bool:
    if all(len(row.form.coeffs) == 1 for row in rows):
        return _intervals(rows, dict(zip(used, local, strict=True)))
    if len(rows) + 2 * len(used) > _MAX_LP_ROWS:
        return True
    system, _ = _system(rows, used, local)
    return isinstance(solve(system, len(used), deadline), Feasible)


End: TypeAlias = tuple[Fraction | None, bool]  # (value or None for infinite, strict)


def _intervals(rows: Iterable[Constraint], box: dict[int, tuple[float, float]]) -> bool:
    """Exact feasibility of one-variable rows: intersect intervals with open/closed ends."""
    lows: dict[int, End] = {i: _bound(lo) for i, (lo, _) in box.items()}
    highs: dict[int, End] = {i: _bound(hi) for i, (_, hi) in box.items()}
    for row in rows:
        ((index, weight),) = row.form.coeffs
        point = -row.form.const / weight
        strict = row.rel == "<"
        if row.rel == "==" or weight > 0:
            highs[index] = _tighter(highs[index], (point, strict), upper=True)
        if row.rel == "==" or weight < 0:
            lows[index] = _tighter(lows[index], (point, strict), upper=False)
    for index in box:
        (lo, lo_strict), (hi, hi_strict) = lows[index], highs[index]
        if lo is not None and hi is not None:
            if lo > hi or (lo == hi and (lo_strict or hi_strict)):
                return False
    return True


def _bound(value: float) -> End:
    return (None, False) if math.isinf(value) else (Fraction(value), False)


def _tighter(old: End, new: End, upper: bool) -> End:
    if old[0] is None or new[0] is None:
        return new if old[0] is None else old
    if old[0] == new[0]:
        return (old[0], old[1] or new[1])
    closer = new[0] < old[0] if upper else new[0] > old[0]
    return new if closer else old


def _system(rows: Sequence[Constraint], used: Sequence[int],
            local: Box) -> tuple[list[Row], list[bool]]:
    """The rows and the finite input bounds as dense rows over ``used``, in a fixed order.

    The second list marks the rows a deep point keeps away from (the path's own
    inequalities; the bounds may be a single value, which leaves no room).
    """
    column = {index: position for position, index in enumerate(used)}
    zero = (Fraction(0),) * len(used)
    system: list[Row] = []
    for row in rows:
        cells = list(zero)
        for index, weight in row.form.coeffs:
            cells[column[index]] = weight
        system.append(Row(tuple(cells), row.rel, -row.form.const))
    room = [row.rel != "==" for row in system]
    for position, (low, high) in enumerate(local):
        for sign, end in ((1, high), (-1, -low)):
            if not math.isinf(end):
                cells = list(zero)
                cells[position] = Fraction(sign)
                system.append(Row(tuple(cells), "<=", Fraction(end)))
                room.append(False)
    return system, room


def feasible(rows: Sequence[Constraint], box: Box,
             deadline: Deadline | None = None) -> bool:
    """Whether the rows and the box have a real solution (True when too big to decide).

    Raises:
        Timeout: the exact LP did not answer before ``deadline``.
    """
    return _feasible((), tuple(rows), box, deadline or Deadline(None))


def witness(rows: Sequence[Constraint], box: Box,
            deadline: Deadline | None = None) -> dict[int, Fraction] | None:
    """A real solution of the rows within the box, as deep inside them as the LP finds.

    Every inequality of the rows gets the shared slack ``t`` (maximised, at most 1), so
    the point keeps away from their boundaries when it can; without room it may lie on a
    non-strict one. The point is checked against every row; ``None`` when infeasible or
    too big.

    Raises:
        Timeout: the exact LP did not answer before ``deadline``.
    """
    live = canonical(row for row in rows if not row.form.is_constant)
    if any(not _holds(row.rel, row.form.const) for row in rows if row.form.is_constant):
        return None
    used = tuple(sorted({i for row in live for i, _ in row.form.coeffs}))
    if len(live) + 2 * len(used) > _MAX_LP_ROWS:
        return None
    local = tuple(box[i] if i < len(box) else (-math.inf, math.inf) for i in used)
    system, room = _system(live, used, local)
    found = deepest(system, len(used), deadline or Deadline(None), room)
    if not isinstance(found, Feasible):
        return None
    return dict(zip(used, found.point, strict=True))
