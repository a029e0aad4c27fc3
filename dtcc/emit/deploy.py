"""What one deployed artefact holds: a feature stage over the raw input, trees behind it.

Most policies are one tree behind a stage the emitters print input by input (identity,
min-max). A vision pipeline is one tree behind a parameterised stage (its kernels); a team
is one tree per agent behind one shared stage (the Battlefield features). ``Deployment`` is
that shape as plain data, so ``render`` and the rule-sheet builder serve every kind: a
policy file becomes one with ``of_policy``, and any other artefact (a team) by its own
``deployment()`` (``Deployable``); the emitters never import a kind.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Protocol

import dtcc.tasks.stages  # noqa: F401  # registers the task stages (battlefield, vision)
from dtcc.ir.features import FeatureStage, Params, StageBlock, stage_for
from dtcc.ir.program import Program
from dtcc.policy import Policy

__all__ = ["Deployable", "Deployment", "Member", "of_policy", "policy_metric_rows"]


@dataclass(frozen=True)
class Member:
    """One tree of a deployment: an agent of a team, or the only tree of a policy."""

    name: str
    """The agent's name (a single policy's is its task id)."""
    policy: Policy
    """Its program (inputs are the stage's outputs) and leaf data (coverage, visits)."""
    role: str = ""
    """One line saying what it mostly does (empty: nothing to say)."""


@dataclass(frozen=True)
class Deployment:
    """One artefact: its stage (by registered name, with its parameters) and its trees."""

    title: str
    """What it is, in a few words (``battlefield team of 12 agents``)."""
    source: str
    """The file format it was compiled from, for the generated files' first lines."""
    stage: str
    params: Params
    members: tuple[Member, ...]
    metric_rows: tuple[tuple[str, str], ...] = ()
    """(figure, value) rows of the artefact's scores for the rule sheet."""
    team: bool = False
    """Several agents: ``act`` takes the agent first."""
    action_words: tuple[str, ...] = ()
    """Each action in words for comments and the rule sheet (empty: the action names)."""

    def words(self, k: int) -> str:
        """Action ``k`` in words."""
        if k < len(self.action_words):
            return self.action_words[k]
        return self.members[0].policy.program.outputs.names[k]

    def feature_stage(self) -> FeatureStage:
        """The registered stage, checked against the first tree's inputs and the parameters."""
        return stage_for(self.stage, self.members[0].policy.program.inputs, self.params)

    def block(self) -> StageBlock:
        """The stage's own templates and data.

        Raises:
            DtccError: the stage is printed input by input (no block of its own).
        """
        from dtcc.errors import DtccError

        code = self.feature_stage().code(self.members[0].policy.program.inputs, self.params)
        if code.block is None:
            raise DtccError("task.features", f"the {self.stage} stage has no templates of "
                                             "its own; render the policy itself")
        return code.block


class Deployable(Protocol):
    """An artefact other than a policy file that ``render`` accepts (a team)."""

    def deployment(self) -> Deployment:
        """The artefact as a stage and its trees."""
        ...


def _figure(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def policy_metric_rows(policy: Policy) -> tuple[tuple[str, str], ...]:
    """The scores of a policy file that has them, as (figure, value) rows."""
    m = policy.metrics
    rows = [("training score (best pair)", m.get("train_mean")),
            ("test mean", m.get("test_mean")), ("test std", m.get("test_std")),
            ("test worst / best", None if m.get("test_min") is None
             else f"{m['test_min']:.4g} / {m['test_max']:.4g}"),
            ("test episodes", m.get("test_episodes"))]
    return tuple((label, _figure(v)) for label, v in rows if v is not None)


def of_policy(policy: Policy, program: Program) -> Deployment:
    """A policy file (``program``: its resolved program) as a one-tree deployment."""
    member = Policy(program, policy.leaves, policy.metrics, policy.provenance, policy.stage)
    found = Deployment(title=program.task_id, source="a dtcc.policy/1 file",
                       stage=policy.stage_kind, params=policy.stage,
                       members=(Member(program.task_id, member),),
                       metric_rows=policy_metric_rows(policy))
    return replace(found, title=f"{program.task_id} {found.block().noun}")
