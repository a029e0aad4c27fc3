"""``simplify --round``: the shortest decimal for every constant that changes no decision seen.

Evolved constants carry 17 significant digits a reviewer cannot use (``-0.01799999``).
Each constant of each test (thresholds and weights, in pre-order) is replaced by the first
of ``f"{v:.1g}"``, ``f"{v:.2g}"``, … under which that test gives the same outcome on every
state of the test episodes that reaches it. Outcomes unchanged on every visited state mean
every decision is unchanged there, so the test episodes replay step for step and the test
score cannot drop; ``dtcc simplify`` re-runs the test anyway and reports both scores. The
guarantee is empirical (the visited states), like the ``visits`` pass, not a proof.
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


def round_policy(policy: Policy, task: TaskSpec, episodes: int,
                 seed: int) -> tuple[Policy, list[str]]:
    """``policy`` with its constants rounded, recorded in its provenance; and a report.

    Raises:
        AssertionError: the rounded policy scores lower on the same test episodes (a dtcc
            bug: unchanged decisions replay the episodes exactly).
    """
    resolved = replace(policy, program=resolve(policy))
    before = test_policy(resolved, task, episodes, seed)
    done = round_constants(resolved.program.tree, visited_states(resolved, task, episodes,
                                                                 seed))
    program = replace(resolved.program, tree=done.tree)
    passes = [*(policy.provenance.get("passes") or []), f"round({episodes} episodes, seed {seed})"]
    rounded = resolved.with_tree(program, passes=passes)
    record = [{"where": c.where, "from": c.before, "to": c.after} for c in done.changes]
    rounded = replace(rounded, provenance={**rounded.provenance, "rounded": record})
    after = test_policy(rounded, task, episodes, seed)
    if after.mean < before.mean:
        raise AssertionError("rounding lowered the test score (a dtcc bug)")
    lines = [f"rounded {len(done.changes)} constants, {done.digits_saved} significant digits "
             f"saved; test mean {before.mean:.4g} before, {after.mean:.4g} after"]
    lines += [f"  {c.where}: {c.before!r} -> {c.after!r}" for c in done.changes]
    return rounded, lines
