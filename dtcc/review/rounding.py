"""``simplify --round``: the shortest decimal for every constant that changes no decision seen.

Evolved constants carry 17 significant digits a reviewer cannot use (``-0.01799999``).
Each constant of each test (thresholds and weights, in pre-order) is replaced by the first
of ``f"{v:.1g}"``, ``f"{v:.2g}"``, … under which that test gives the same outcome on every
state of the test episodes that reaches it. Outcomes unchanged on every visited state mean
every decision is unchanged there, so the test episodes replay step for step and the test
score cannot drop; ``dtcc simplify`` re-runs the test anyway and reports both scores. The
guarantee is empirical (the visited states), like the ``visits`` pass, not a proof.

``--round proven`` (:func:`round_proven`) is the proven mode: a constant is replaced only
when no state within the bounds that reaches its node lies between the old and the new
constant, i.e. the test's outcome under the new constant equals the old one for every such
state. That is decided by the same exact LP as ``deadcode``: the path's rows, the old test
as it was taken and the new one as not (and the other way round) must be infeasible over
the bounds, the float tests widened by their rounding as there. The rounded tree decides
as the original on every observation in the bounds; a reached node's test whose threshold
splits the states reaching it keeps its constant, so this mode rounds far fewer constants
(mostly where the path leaves slack). The report counts both modes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from dtcc.emit import resolve
from dtcc.ir.execute import act, features
from dtcc.ir.interpret import test as holds_at
from dtcc.ir.nodes import BinOp, Call, Compare, Const, Expr, Leaf, Neg, Split, Tree
from dtcc.ir.text import compare_to_text
from dtcc.ir.walk import splits
from dtcc.passes.deadcode import NEGATION, feasible, learn, tighten
from dtcc.passes.exact_lp import Deadline, Timeout
from dtcc.passes.linear import Constraint
from dtcc.policy import Policy
from dtcc.rl.episodes import episode_seeds
from dtcc.rl.scoring import TEST_SPAWN_KEY, test_policy
from dtcc.tasks import TaskSpec

__all__ = ["Change", "Rounding", "round_constants", "round_policy", "significant",
           "visited_states"]

State = tuple[float, ...]


@dataclass(frozen=True)
class Change:
    """One constant rounded: where (the test as it was), the old and the new double."""

    where: str
    before: float
    after: float


@dataclass(frozen=True)
class Rounding:
    """The rounded tree, what changed, and how many significant digits that saved."""

    tree: Tree
    changes: tuple[Change, ...]
    digits_saved: int


def significant(value: float) -> int:
    """Significant digits of the shortest repr of ``value`` (``0.018`` has 2)."""
    mantissa = repr(abs(value)).split("e")[0].replace(".", "").lstrip("0")
    return max(len(mantissa.rstrip("0")) if "." in repr(value) else len(mantissa), 1)


def visited_states(policy: Policy, task: TaskSpec, episodes: int, seed: int,
                   raw: bool = False) -> list[State]:
    """Every state the greedy test episodes visit (``dtcc test``'s episode seeds).

    States are the tree's inputs, or the raw observations with ``raw``.
    """
    program = resolve(policy)
    seeds = episode_seeds(np.random.SeedSequence(seed, spawn_key=TEST_SPAWN_KEY), episodes,
                          "test")
    found: set[State] = set()
    env = task.make()
    try:
        for env_seed in seeds:
            obs, _ = env.reset(seed=env_seed)
            done = False
            while not done:
                values = [float(v) for v in obs]
                found.add(tuple(values) if raw else features(program, values))
                answer = act(program, values)
                action = np.asarray(answer) if isinstance(answer, tuple) else answer
                obs, _, terminated, truncated, _ = env.step(action)
                done = bool(terminated or truncated)
    finally:
        env.close()
    return sorted(found)


def round_constants(tree: Tree, states: Sequence[State]) -> Rounding:
    """Round every test constant as far as the visited states allow (see the module doc)."""
    reaching = _reaching(tree, states)
    tests = [split.test for split in splits(tree)]
    changes: list[Change] = []
    saved = 0
    for index, test in enumerate(tests):
        seen = reaching[index]
        wanted = [holds_at(test, s) for s in seen]
        current = test
        for position, value in enumerate(_constants(test)):
            for digits in range(1, significant(value)):
                candidate = float(f"{value:.{digits}g}")
                trial = _replace(current, position, candidate)
                if all(holds_at(trial, s) == w for s, w in zip(seen, wanted, strict=True)):
                    changes.append(Change(compare_to_text(test), value, candidate))
                    saved += significant(value) - significant(candidate)
                    current = trial
                    break
        tests[index] = current
    return Rounding(_rebuild(tree, iter(tests)), tuple(changes), saved)


def round_proven(tree: Tree, bounds: Sequence[tuple[float, float]],
                 timeout: float | None = 2.0) -> Rounding:
    """Round each constant only within the slack its node's path leaves (see the module doc).

    Args:
        tree: the (resolved) tree over its inputs.
        bounds: sound bounds of those inputs (``proof_bounds``: the enforced ones).
        timeout: seconds one candidate's proof may take; past it the constant is kept.
    """
    box = tuple((float(lo), float(hi)) for lo, hi in bounds)
    changes: list[Change] = []
    saved = 0
    tests: list[Compare] = []
    stack: list[tuple[Tree, tuple[Constraint, ...], tuple[tuple[float, float], ...]]] = [
        (tree, (), box)]
    while stack:  # pre-order, as ``splits`` and ``_rebuild`` walk
        node, path, region = stack.pop()
        if not isinstance(node, Split):
            continue
        test = current = node.test
        for position, value in enumerate(_constants(test)):
            for digits in range(1, significant(value)):
                candidate = float(f"{value:.{digits}g}")
                trial = _replace(current, position, candidate)
                if _same(current, trial, path, region, timeout):
                    changes.append(Change(compare_to_text(test), value, candidate))
                    saved += significant(value) - significant(candidate)
                    current = trial
                    break
        tests.append(current)
        then_box = tighten(region, test, test.op)
        other_box = tighten(region, test, NEGATION[test.op])
        stack.append((node.other, path + learn(test, NEGATION[test.op], other_box), other_box))
        stack.append((node.then, path + learn(test, test.op, then_box), then_box))
    return Rounding(_rebuild(tree, iter(tests)), tuple(changes), saved)


def _same(old: Compare, new: Compare, path: tuple[Constraint, ...],
          region: tuple[tuple[float, float], ...], timeout: float | None) -> bool:
    """Proven: every state in ``region`` on ``path`` gets the same outcome from both tests."""
    if any(lo > hi for lo, hi in region):
        return True  # the node is unreachable: nothing reaches it to differ
    deadline = Deadline(timeout)
    try:
        for first, second in ((old.op, NEGATION[new.op]), (NEGATION[old.op], new.op)):
            if first in ("!=",) or second in ("!=",):
                return False  # learn() says nothing about a disjunction: not provable here
            narrowed = tighten(tighten(region, old, first), new, second)
            if any(lo > hi for lo, hi in narrowed):
                continue
            rows = [*path, *learn(old, first, narrowed), *learn(new, second, narrowed)]
            if feasible(rows, narrowed, deadline):
                return False
    except Timeout:
        return False
    return True


def _reaching(tree: Tree, states: Sequence[State]) -> list[list[State]]:
    """Per split (pre-order), the states whose path passes through it."""
    order = {id(split): i for i, split in enumerate(splits(tree))}
    found: list[list[State]] = [[] for _ in order]
    for state in states:
        node = tree
        while isinstance(node, Split):
            found[order[id(node)]].append(state)
            node = node.then if holds_at(node.test, state) else node.other
    return found


def _constants(test: Compare) -> list[float]:
    out: list[float] = []

    def walk(expr: Expr) -> None:
        match expr:
            case Const(value=value):
                out.append(value)
            case Neg(operand=operand):
                walk(operand)
            case BinOp(left=left, right=right):
                walk(left)
                walk(right)
            case Call(args=args):
                for arg in args:
                    walk(arg)
            case _:
                pass

    walk(test.left)
    walk(test.right)
    return out


def _replace(test: Compare, position: int, value: float) -> Compare:
    count = [0]

    def walk(expr: Expr) -> Expr:
        match expr:
            case Const():
                count[0] += 1
                return Const(value) if count[0] - 1 == position else expr
            case Neg(operand=operand):
                return Neg(walk(operand))
            case BinOp(op=op, left=left, right=right):
                return BinOp(op, walk(left), walk(right))
            case Call(fn=fn, args=args):
                return Call(fn, tuple(walk(a) for a in args))
            case _:
                return expr

    return Compare(test.op, walk(test.left), walk(test.right))


def _rebuild(tree: Tree, tests: object) -> Tree:
    """The tree with its tests taken, in pre-order, from the iterator ``tests``."""
    match tree:
        case Leaf():
            return tree
        case Split(then=then, other=other):
            test = next(tests)  # type: ignore[call-overload]
            return Split(test, _rebuild(then, tests), _rebuild(other, tests))
        case _:
            raise TypeError(f"not a tree node: {type(tree).__name__}")


def round_policy(policy: Policy, task: TaskSpec, episodes: int, seed: int,
                 mode: str = "empirical") -> tuple[Policy, list[str]]:
    """``policy`` with its constants rounded, recorded in its provenance; and a report.

    ``mode`` is ``"empirical"`` (keep the decisions on the test episodes' states) or
    ``"proven"`` (:func:`round_proven` within the task's enforced bounds); both are
    computed and the report gives how many constants each rounds.

    Raises:
        ValueError: an unknown mode.
        AssertionError: the rounded policy scores lower on the same test episodes (a dtcc
            bug: unchanged decisions replay the episodes exactly).
    """
    from dtcc.passes.simplify import proof_bounds

    if mode not in ("empirical", "proven"):
        raise ValueError(f"unknown rounding mode {mode!r}")
    resolved = replace(policy, program=resolve(policy))
    before = test_policy(resolved, task, episodes, seed)
    empirical = round_constants(resolved.program.tree, visited_states(resolved, task, episodes,
                                                                      seed))
    proven = round_proven(resolved.program.tree, proof_bounds(resolved, task))
    done = proven if mode == "proven" else empirical
    program = replace(resolved.program, tree=done.tree)
    step = (f"round(proven, within {task.id}'s enforced bounds)" if mode == "proven"
            else f"round({episodes} episodes, seed {seed})")
    passes = [*(policy.provenance.get("passes") or []), step]
    rounded = resolved.with_tree(program, passes=passes)
    record = [{"where": c.where, "from": c.before, "to": c.after} for c in done.changes]
    rounded = replace(rounded, provenance={**rounded.provenance, "rounded": record})
    after = test_policy(rounded, task, episodes, seed)
    if after.mean < before.mean:
        raise AssertionError("rounding lowered the test score (a dtcc bug)")
    how = ("proven: no state within the enforced bounds that reaches the node lies between "
           "the old and the new constant" if mode == "proven" else
           "empirical: every decision kept on the test episodes' states, not a proof")
    other, count = (("empirical", len(empirical.changes)) if mode == "proven"
                    else ("proven", len(proven.changes)))
    lines = [f"rounded {len(done.changes)} constants ({how}), {done.digits_saved} significant "
             f"digits saved; test mean {before.mean:.4g} before, {after.mean:.4g} after",
             f"  the {other} mode rounds {count} constants of this policy"]
    lines += [f"  {c.where}: {c.before!r} -> {c.after!r}" for c in done.changes]
    return rounded, lines
