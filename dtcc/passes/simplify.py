"""Simplify a trained policy: proven rewrites first, then the thesis' empirical pruning.

Order matters and is fixed: ``algebra`` (tidy conditions) → ``deadcode`` (remove branches
proven unreachable within the task's sound input bounds) → ``merge`` (collapse splits whose
sides decide alike) are *proven* to keep every decision; ``visits`` (drop branches no test
episode reached) → ``merge`` are *empirical*, exact only on the visited region. The report
keeps the two apart so a reviewer knows which removals rest on a proof.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from dtcc.ir.nodes import Action, Slot, Tree
from dtcc.ir.walk import depth, leaves, splits
from dtcc.metrics import complexity
from dtcc.passes import algebra, deadcode, merge, visits
from dtcc.policy import LeafStats, Policy
from dtcc.rl import resolve_leaves
from dtcc.rl.scoring import TEST_SPAWN_KEY, test_policy
from dtcc.tasks import TaskSpec

__all__ = ["Figures", "Simplified", "proof_bounds", "simplify"]

PROVEN = ("algebra", "deadcode", "merge")
"""The passes that keep every decision, in the order they run."""


@dataclass(frozen=True, slots=True)
class Figures:
    """Size, complexity and test score of one version of the tree."""

    splits: int
    leaves: int
    depth: int
    complexity_M: float
    test_mean: float | None = None

    @staticmethod
    def of(tree: Tree, test_mean: float | None = None) -> Figures:
        """Measure a tree."""
        return Figures(len(splits(tree)), len(leaves(tree)), depth(tree), complexity(tree),
                       test_mean)


@dataclass(frozen=True)
class Simplified:
    """The simplified policy and what each kind of pass removed."""

    policy: Policy
    before: Figures
    after: Figures
    proven_removed: int
    empirical_removed: int
    passes: tuple[str, ...]


def proof_bounds(policy: Policy, task: TaskSpec) -> list[tuple[float, float]]:
    """Sound bounds of the tree's inputs: the task's enforced bounds after the features.

    Only ``TaskSpec.enforced`` is sound (the space's bounds are not: gymnasium does not
    keep observations inside them). A ``minmax`` program maps them through the same
    ``(x - low) / (high - low)`` the targets compute, which is monotone in ``x``, and widens
    the result by one ulp.
    """
    raw = list(task.enforced)
    if policy.program.features.kind != "minmax":
        return raw
    mapped = []
    for (lo, hi), spec in zip(raw, policy.program.inputs, strict=True):
        span = spec.high - spec.low
        low = (lo - spec.low) / span if math.isfinite(lo) else -math.inf
        high = (hi - spec.low) / span if math.isfinite(hi) else math.inf
        mapped.append((math.nextafter(low, -math.inf), math.nextafter(high, math.inf)))
    return mapped


def proven(tree: Tree, bounds: list[tuple[float, float]] | None) -> Tree:
    return merge(deadcode(algebra(tree), bounds))


def resolved(policy: Policy) -> Policy:
    """The policy with every ``Learned()`` leaf fixed to the action its leaf table records.

    The passes must see fixed actions: two learned leaves look alike to ``merge`` even when
    Q-learning gave them different actions. ``dtcc compile`` resolves the same way.

    Raises:
        DtccError: a learned leaf whose table entry records no action.
    """
    continuous = policy.program.outputs.kind == "continuous"
    tree = resolve_leaves(policy.program.tree, policy.leaf_actions(), slots=continuous)
    return replace(policy, program=replace(policy.program, tree=tree))


def simplify(policy: Policy, task: TaskSpec, episodes: int = 100, seed: int = 0,
             proof_only: bool = False, backend: str = "auto") -> Simplified:
    """Run the passes on a resolved policy and re-test it on the same test episodes.

    ``backend`` runs the test and visit episodes (a run's ``[fitness] backend``).
    """
    policy = resolved(policy)
    tree = policy.program.tree
    before_test = test_policy(policy, task, episodes, seed, backend=backend)
    kept = proven(tree, proof_bounds(policy, task))
    names = list(PROVEN)
    final = kept
    if not proof_only:
        test_seed = np.random.SeedSequence(seed, spawn_key=TEST_SPAWN_KEY)
        outputs = policy.program.outputs
        pruned, _ = visits(kept, task, episodes, test_seed, features=policy.program.features,
                           table=outputs.table if outputs.kind == "continuous" else None,
                           backend=backend)
        final = merge(pruned)
        names += [f"visits({episodes} episodes, seed {seed})", "merge"]
    program = replace(policy.program, tree=final)
    draft = Policy(program, {leaf.id: LeafStats(action=action_of(leaf.output))
                             for leaf in leaves(final)}, policy.metrics, policy.provenance)
    # Coverage is measured on the final tree over the same test episodes visits counted on.
    after_test = test_policy(draft, task, episodes, seed, backend=backend)
    shares = _coverage(after_test.leaf_visits)
    table = {leaf.id: LeafStats(action=action_of(leaf.output), coverage=shares.get(leaf.id, 0.0))
             for leaf in leaves(final)}
    done = tuple(policy.provenance.get("passes") or ()) + tuple(names)
    result = draft.with_tree(program, passes=list(done))
    metrics = {**result.metrics, "test_mean": after_test.mean, "test_std": after_test.std,
               "test_episodes": len(after_test.returns), "solved": after_test.solved,
               "solved_share": after_test.solved_share}
    result = replace(result, leaves=table, metrics=metrics)
    return Simplified(result, Figures.of(tree, before_test.mean),
                      Figures.of(final, after_test.mean),
                      len(splits(tree)) - len(splits(kept)),
                      len(splits(kept)) - len(splits(final)), done)


def action_of(output: object) -> int | None:
    """A fixed leaf's action index, or slot index for a continuous policy."""
    return output.k if isinstance(output, Action | Slot) else None


def _coverage(counts: dict[int, int]) -> dict[int, float]:
    total = sum(counts.values()) or 1
    return {leaf: n / total for leaf, n in counts.items()}
