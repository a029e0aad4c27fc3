"""A vision pipeline as a ``best.policy.json``: the kernels are its feature stage.

The document is an ordinary ``dtcc.policy/1`` policy whose tree reads ``kernel{i}_x`` /
``kernel{i}_y`` (``task.kind = "atari"``, ``task.features = "identity"``: the tree reads the
stage's coordinates as they are) plus the optional ``stage`` object holding the kernels
(``dtcc.policy_schema`` checks its types, ``dtcc.policy`` its shape against the inputs).
"""

from __future__ import annotations

from typing import Any

from dtcc.errors import PolicyError
from dtcc.ir.nodes import Tree
from dtcc.ir.program import Outputs, Program
from dtcc.kinds.vision.stage import VisionStage
from dtcc.policy import Policy
from dtcc.tasks.atari import atari_task

__all__ = ["is_pipeline", "make_policy", "pipeline_parts"]

TASK_KIND = "atari"


def make_policy(stage: VisionStage, tree: Tree, env_id: str, action_names: tuple[str, ...],
                metrics: dict[str, Any], provenance: dict[str, Any]) -> Policy:
    """The policy document of a pipeline."""
    program = Program(inputs=stage.inputs(), tree=tree,
                      outputs=Outputs("discrete", action_names), task_id=env_id,
                      task_kind=TASK_KIND)
    structure = Policy(program).with_tree(program).metrics
    return Policy(program, {}, {**structure, **metrics}, provenance, stage.to_json())


def is_pipeline(policy: Policy) -> bool:
    """Whether a policy is a vision pipeline."""
    return policy.stage is not None and policy.stage.get("kind") == "vision"


def pipeline_parts(policy: Policy, source: str = "policy") -> tuple[VisionStage, Tree]:
    """The stage and tree of a pipeline policy, checked against a known Atari task."""
    if not is_pipeline(policy) or policy.stage is None:
        raise PolicyError(source, "is not a vision pipeline (no vision stage)")
    task = atari_task(policy.program.task_id)
    if policy.program.outputs.count != task.n_actions:
        raise PolicyError(f"{source}: task.outputs.names", f"names {policy.program.outputs.count}"
                          f" actions but {task.id} pipelines choose among {task.n_actions}")
    return VisionStage.from_json(policy.stage), policy.program.tree
