"""Exact, checked, time-bounded feasibility of small systems of rational linear rows.

The proofs of ``deadcode`` and ``verify`` rest on one question: do the rows ``a·x < b``,
``a·x <= b``, ``a·x == b`` (``x`` real and free) have a common solution? sympy's simplex
answered it before, and was once seen to return an "optimal" point that broke rows and to
run for minutes on a 10-row system; an answer the proofs rely on must not be taken on
trust. Here every answer carries its evidence and the evidence is checked exactly:

- *feasible* comes with a point; it is substituted back into every row in ``Fraction``
  arithmetic (strict rows strictly);
- *infeasible* comes with multipliers ``y`` (Motzkin's transposition theorem): ``y >= 0``
  on inequalities, ``Σ y_i a_i = 0``, and ``Σ y_i b_i < 0``, or ``= 0`` with some strict row
  weighted. Such ``y`` exist exactly when the rows have no solution, so a checked one is a
  proof of infeasibility.

Two exact methods produce the evidence: a rational two-phase simplex with Bland's rule
(it cannot cycle, so it ends) that maximises a shared slack ``t`` on the rows and reads
the multipliers off its final tableau; and, when its evidence does not check, Fourier–
Motzkin elimination, which tracks the multipliers of every derived row and builds a point
by back-substitution. Both look at a monotonic deadline between steps; past it the
question is answered :class:`Timeout`, which callers must treat as "not decided".
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Literal, TypeAlias

__all__ = ["Deadline", "Infeasible", "Feasible", "Row", "Timeout", "certifies", "deepest",
           "fourier_motzkin", "satisfies", "simplex", "solve"]

Rel: TypeAlias = Literal["<", "<=", "=="]
_ZERO = Fraction(0)
_ONE = Fraction(1)
_FM_ROWS = 4000  # Fourier–Motzkin past this many rows is given up (it grows doubly exponentially)


@dataclass(frozen=True, slots=True)
class Row:
    """``Σ coeffs[j]·x_j rel rhs`` with dense coefficients (one per variable)."""

    coeffs: tuple[Fraction, ...]
    rel: Rel
    rhs: Fraction


@dataclass(frozen=True, slots=True)
class Feasible:
    """A point that satisfies every row (checked)."""

    point: tuple[Fraction, ...]


@dataclass(frozen=True, slots=True)
class Infeasible:
    """Multipliers, one per row, proving that no point satisfies the rows (checked)."""

    multipliers: tuple[Fraction, ...]


class Timeout(Exception):
    """The deadline passed before an answer was found and checked."""


class Deadline:
    """A point in monotonic time; ``check`` raises :class:`Timeout` once it has passed."""

    def __init__(self, seconds: float | None) -> None:
        self.end = None if seconds is None else time.monotonic() + seconds

    def check(self) -> None:
        """Raise :class:`Timeout` when the time is up (cheap: called between pivots)."""
        if self.end is not None and time.monotonic() > self.end:
            raise Timeout


def _dot(a: Sequence[Fraction], b: Sequence[Fraction]) -> Fraction:
    return sum((x * y for x, y in zip(a, b, strict=True)), _ZERO)


def satisfies(rows: Sequence[Row], point: Sequence[Fraction]) -> bool:
    """Whether ``point`` satisfies every row exactly."""
    for row in rows:
        value = _dot(row.coeffs, point)
        if not (value < row.rhs if row.rel == "<" else value <= row.rhs if row.rel == "<="
                else value == row.rhs):
            return False
    return True


def certifies(rows: Sequence[Row], multipliers: Sequence[Fraction], width: int) -> bool:
    """Whether ``multipliers`` are a Motzkin certificate that ``rows`` have no solution."""
    if len(multipliers) != len(rows):
        return False
    if any(y < 0 for y, row in zip(multipliers, rows, strict=True) if row.rel != "=="):
        return False
    for j in range(width):
        if sum((y * row.coeffs[j] for y, row in zip(multipliers, rows, strict=True)), _ZERO):
            return False
    total = sum((y * row.rhs for y, row in zip(multipliers, rows, strict=True)), _ZERO)
    strict = any(y > 0 for y, row in zip(multipliers, rows, strict=True) if row.rel == "<")
    return total < 0 or (total == 0 and strict)


def solve(rows: Sequence[Row], width: int, deadline: Deadline) -> Feasible | Infeasible:
    """Feasibility with checked evidence: the simplex first, Fourier–Motzkin if it fails.

    Raises:
        Timeout: neither method found checked evidence before the deadline.
    """
    strict = tuple(row.rel == "<" for row in rows)
    answer = _checked(rows, width, simplex(rows, width, strict, deadline))
    if answer is None:
        answer = _checked(rows, width, fourier_motzkin(rows, width, deadline))
    if answer is None:
        raise Timeout  # both methods' evidence failed its check: no answer, not a wrong one
    return answer


def deepest(rows: Sequence[Row], width: int, deadline: Deadline,
            room: Sequence[bool]) -> Feasible | Infeasible:
    """Like :func:`solve`, but the point keeps away from the rows marked in ``room``.

    The shared slack ``t`` is put on those rows (and the strict ones) first: a point with
    ``t > 0`` is strictly inside them all. Without such room, on the strict rows only.

    Raises:
        Timeout: no checked answer before the deadline.
    """
    inner = tuple(r or row.rel == "<" for r, row in zip(room, rows, strict=True))
    if any(inner):
        found = simplex(rows, width, inner, deadline)
        if isinstance(found, Feasible) and satisfies(rows, found.point):
            return found
    return solve(rows, width, deadline)


def _checked(rows: Sequence[Row], width: int,
             answer: Feasible | Infeasible | None) -> Feasible | Infeasible | None:
    if isinstance(answer, Feasible) and satisfies(rows, answer.point):
        return answer
    if isinstance(answer, Infeasible) and certifies(rows, answer.multipliers, width):
        return answer
    return None


# --- the simplex -------------------------------------------------------------------------

def simplex(rows: Sequence[Row], width: int, slack: Sequence[bool],
            deadline: Deadline) -> Feasible | Infeasible | None:
    """Maximise ``t <= 1`` subject to ``a·x + t·[slack] (rel) b``; read the evidence off.

    ``x`` and ``t`` are free (each split as ``p - q``, both ``>= 0``); an equality is two
    inequalities. With ``t* > 0`` the point satisfies the strict rows strictly. Otherwise
    the dual multipliers ``y`` satisfy ``Σ y a = 0`` and ``Σ y b = t* <= 0``, which is the
    certificate when the rows marked strict are the ones given ``t``. ``None`` when the
    result says neither (e.g. ``t* <= 0`` with slack on non-strict rows).

    Raises:
        Timeout: the deadline passed between two pivots.
    """
    matrix, rhs, owner = _standard(rows, width, slack)
    cost = [_ZERO] * (2 * width) + [_ONE, -_ONE]
    result = _maximise(cost, matrix, rhs, deadline)
    if result[0] == "infeasible":
        return Infeasible(_fold(result[2], owner, len(rows)))
    if result[0] == "unbounded":
        return None
    _, columns, duals = result
    point = tuple(columns[j] - columns[width + j] for j in range(width))
    t = columns[2 * width] - columns[2 * width + 1]
    needs_room = any(row.rel == "<" for row in rows)
    if t > 0 or not needs_room:
        return Feasible(point)
    return Infeasible(_fold(duals, owner, len(rows)))


def _standard(rows: Sequence[Row], width: int,
              slack: Sequence[bool]) -> tuple[list[list[Fraction]], list[Fraction], list[int]]:
    """``A w <= b`` over ``w = (p, q, p_t, q_t) >= 0``; ``owner`` maps each line to its row.

    An equality's second line is recorded as ``-(k + 1)`` so its multiplier is subtracted.
    """
    matrix: list[list[Fraction]] = []
    rhs: list[Fraction] = []
    owner: list[int] = []
    for k, row in enumerate(rows):
        t = _ONE if slack[k] and row.rel != "==" else _ZERO
        for sign, tag in ((_ONE, k), (-_ONE, -(k + 1))) if row.rel == "==" else ((_ONE, k),):
            coeffs = [sign * c for c in row.coeffs]
            matrix.append([*coeffs, *(-c for c in coeffs), sign * t, -sign * t])
            rhs.append(sign * row.rhs)
            owner.append(tag)
    matrix.append([_ZERO] * (2 * width) + [_ONE, -_ONE])  # t <= 1
    rhs.append(_ONE)
    owner.append(len(rows))
    return matrix, rhs, owner


def _fold(duals: Sequence[Fraction], owner: Sequence[int], count: int) -> tuple[Fraction, ...]:
    """Per-line multipliers back to one per row (the ``t <= 1`` line's is dropped)."""
    folded = [_ZERO] * count
    for y, tag in zip(duals, owner, strict=True):
        if tag == count:
            continue
        if tag >= 0:
            folded[tag] += y
        else:
            folded[-tag - 1] -= y
    return tuple(folded)


_Result: TypeAlias = (tuple[Literal["optimal"], list[Fraction], list[Fraction]]
                      | tuple[Literal["infeasible"], None, list[Fraction]]
                      | tuple[Literal["unbounded"], None, None])


class _Tableau:
    """Rows ``Σ_j T[i][j] w_j = rhs_i`` in canonical form for ``basis``, plus the cost row.

    Columns: the ``n`` variables, ``m`` slacks, then the artificial ``w_0`` of phase one.
    The cost row ``q`` stands for ``z = q0 - Σ q_j w_j``; a negative ``q_j`` can enter.
    """

    def __init__(self, matrix: Sequence[Sequence[Fraction]], rhs: Sequence[Fraction]) -> None:
        self.m, self.n = len(matrix), len(matrix[0])
        size = self.n + self.m + 1
        self.rows: list[list[Fraction]] = []
        for i, line in enumerate(matrix):
            cells = [*line, *([_ZERO] * (self.m + 1)), rhs[i]]
            cells[self.n + i] = _ONE
            cells[size - 1] = -_ONE
            self.rows.append(cells)
        self.basis = [self.n + i for i in range(self.m)]
        self.cost: list[Fraction] = [_ZERO] * (size + 1)

    @property
    def artificial(self) -> int:
        """The column of ``w_0``."""
        return self.n + self.m

    def pivot(self, r: int, e: int) -> None:
        """Make column ``e`` basic in row ``r`` (Gauss–Jordan on every row and the cost)."""
        line = self.rows[r]
        scale = line[e]
        self.rows[r] = line = [v / scale for v in line]
        for i, other in enumerate(self.rows):
            factor = other[e]
            if i != r and factor:
                self.rows[i] = [a - factor * b for a, b in zip(other, line, strict=True)]
        factor = self.cost[e]
        if factor:
            self.cost = [a - factor * b for a, b in zip(self.cost, line, strict=True)]
        self.basis[r] = e

    def set_cost(self, weights: Sequence[Fraction]) -> None:
        """Maximise ``Σ weights_j w_j`` from the current basis (reduced costs recomputed)."""
        self.cost = [-w for w in weights] + [_ZERO]
        for i, b in enumerate(self.basis):
            factor = self.cost[b]
            if factor:
                self.cost = [a - factor * v for a, v in zip(self.cost, self.rows[i],
                                                            strict=True)]

    def run(self, allowed: int, deadline: Deadline) -> bool:
        """Pivot by Bland's rule over columns ``< allowed``; False when unbounded."""
        while True:
            deadline.check()
            entering = next((j for j in range(allowed) if self.cost[j] < 0), None)
            if entering is None:
                return True
            best: tuple[Fraction, int, int] | None = None
            for i, line in enumerate(self.rows):
                if line[entering] > 0:
                    key = (line[-1] / line[entering], self.basis[i], i)
                    if best is None or key[:2] < best[:2]:
                        best = key
            if best is None:
                return False
            self.pivot(best[2], entering)

    def duals(self) -> list[Fraction]:
        """The multipliers of the rows: the cost row at the slack columns."""
        return [self.cost[self.n + i] for i in range(self.m)]

    def values(self) -> list[Fraction]:
        """The basic solution over the ``n`` variables."""
        found = [_ZERO] * self.n
        for i, b in enumerate(self.basis):
            if b < self.n:
                found[b] = self.rows[i][-1]
        return found


def _maximise(cost: Sequence[Fraction], matrix: Sequence[Sequence[Fraction]],
              rhs: Sequence[Fraction], deadline: Deadline) -> _Result:
    """``max cost·w`` s.t. ``matrix·w <= rhs``, ``w >= 0`` (Chvátal's one-artificial start)."""
    table = _Tableau(matrix, rhs)
    if any(b < 0 for b in rhs):
        weights = [_ZERO] * (table.n + table.m) + [-_ONE]
        table.set_cost(weights)
        worst = min(range(table.m), key=lambda i: (rhs[i], i))
        table.pivot(worst, table.artificial)
        table.run(table.artificial + 1, deadline)
        if table.cost[-1] < 0:  # max(-w_0) < 0: no feasible point
            return ("infeasible", None, table.duals())
        _drive_out(table)
    table.set_cost([*cost, *([_ZERO] * (table.m + 1))])
    if not table.run(table.artificial, deadline):
        return ("unbounded", None, None)
    return ("optimal", table.values(), table.duals())


def _drive_out(table: _Tableau) -> None:
    """After phase one, take ``w_0`` (at zero) out of the basis so phase two never moves it."""
    a = table.artificial
    for i, b in enumerate(table.basis):
        if b == a:
            column = next((j for j in range(a) if table.rows[i][j] != 0), None)
            if column is not None:
                table.pivot(i, column)
    for line in table.rows:
        line[a] = _ZERO


# --- Fourier–Motzkin ---------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class _Derived:
    """``coeffs·x rel rhs`` obtained as ``Σ weights_i · row_i`` (the original rows)."""

    coeffs: tuple[Fraction, ...]
    strict: bool
    rhs: Fraction
    weights: tuple[Fraction, ...]


def fourier_motzkin(rows: Sequence[Row], width: int,
                    deadline: Deadline) -> Feasible | Infeasible | None:
    """Eliminate the variables one by one, keeping every derived row's multipliers.

    A derived row ``0 rel b`` that is false is the certificate; when none is, the stages
    are walked back to choose each variable inside its interval. ``None`` when the rows
    grow past a few thousand.

    Raises:
        Timeout: the deadline passed between two combinations.
    """
    stages = [_initial(rows)]
    for j in range(width):
        deadline.check()
        for row in stages[-1]:
            if not any(row.coeffs) and (row.rhs < 0 or (row.rhs == 0 and row.strict)):
                return Infeasible(row.weights)
        nxt = _eliminate(stages[-1], j, deadline)
        if nxt is None:
            return None
        stages.append(nxt)
    for row in stages[-1]:
        if row.rhs < 0 or (row.rhs == 0 and row.strict):
            return Infeasible(row.weights)
    point = [_ZERO] * width
    for j in reversed(range(width)):
        point[j] = _choose(stages[j], j, point)
    return Feasible(tuple(point))


def _initial(rows: Sequence[Row]) -> list[_Derived]:
    count = len(rows)
    found: list[_Derived] = []
    for k, row in enumerate(rows):
        unit = tuple(_ONE if i == k else _ZERO for i in range(count))
        found.append(_Derived(row.coeffs, row.rel == "<", row.rhs, unit))
        if row.rel == "==":  # a == b is a <= b and -a <= -b
            found.append(_Derived(tuple(-c for c in row.coeffs), False, -row.rhs,
                                  tuple(-w for w in unit)))
    return found


def _normal(row: _Derived) -> _Derived:
    """The row scaled (by a positive number) so its first non-zero coefficient is ±1."""
    lead = next((abs(c) for c in row.coeffs if c), None)
    if lead is None or lead == 1:
        return row
    return _Derived(tuple(c / lead for c in row.coeffs), row.strict, row.rhs / lead,
                    tuple(w / lead for w in row.weights))


def _tightest(rows: Sequence[_Derived]) -> list[_Derived]:
    """One row per direction (the tightest), and no constant row that is true anyway."""
    best: dict[tuple[Fraction, ...], _Derived] = {}
    for row in rows:
        if not any(row.coeffs) and (row.rhs > 0 or (row.rhs == 0 and not row.strict)):
            continue
        old = best.get(row.coeffs)
        if old is None or (row.rhs, not row.strict) < (old.rhs, not old.strict):
            best[row.coeffs] = row
    return list(best.values())


def _eliminate(system: list[_Derived], j: int, deadline: Deadline) -> list[_Derived] | None:
    """The rows without ``x_j``: each upper bound combined with each lower bound.

    Of the rows pointing the same way only the tightest is kept: it implies the others.
    """
    kept = [row for row in system if row.coeffs[j] == 0]
    uppers = [row for row in system if row.coeffs[j] > 0]
    lowers = [row for row in system if row.coeffs[j] < 0]
    for up in uppers:
        deadline.check()
        for low in lowers:
            a, b = -low.coeffs[j], up.coeffs[j]  # a·up + b·low cancels x_j
            kept.append(_normal(_Derived(
                tuple(a * u + b * v for u, v in zip(up.coeffs, low.coeffs, strict=True)),
                up.strict or low.strict, a * up.rhs + b * low.rhs,
                tuple(a * u + b * v for u, v in zip(up.weights, low.weights, strict=True)))))
        if len(kept) > _FM_ROWS:
            return None
    return _tightest(kept)


def _choose(system: list[_Derived], j: int, point: list[Fraction]) -> Fraction:
    """A value of ``x_j`` inside every row of its stage, later variables already chosen."""
    low: tuple[Fraction, bool] | None = None
    high: tuple[Fraction, bool] | None = None
    for row in system:
        c = row.coeffs[j]
        if c == 0:
            continue
        rest = row.rhs - sum((row.coeffs[k] * point[k] for k in range(j + 1, len(point))),
                             _ZERO)
        end = (rest / c, row.strict)
        if c > 0 and (high is None or end[0] < high[0] or (end[0] == high[0] and end[1])):
            high = end
        if c < 0 and (low is None or end[0] > low[0] or (end[0] == low[0] and end[1])):
            low = end
    if low is None and high is None:
        return _ZERO
    if low is None:
        assert high is not None
        return high[0] - 1 if high[1] else high[0]
    if high is None:
        return low[0] + 1 if low[1] else low[0]
    return low[0] if low[0] == high[0] else (low[0] + high[0]) / 2
