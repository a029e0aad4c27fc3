"""The Evaluator seam of vision runs: one job = one (kernels, tree) pair on a few episodes.

A job is small plain data (the integer kernels, the typed tree, the episode seeds, the
step cap); a :class:`PairWorker`, built once per worker process, holds the ALE environment.
Each episode builds a :class:`~dtcc.kinds.vision.stage.Scanner` around its first frame, so the
stage costs a sparse update per step (see ``dtcc.kinds.vision.stage``); in ``NoFrameskip``
games the steps an earlier evaluation already took are not emulated again
(``dtcc.kinds.vision.prefix``).
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass
from typing import Any

import numpy as np

from dtcc.ir.nodes import Tree
from dtcc.kinds.vision.behaviour import tree_actions
from dtcc.kinds.vision.prefix import PrefixCache, shares_prefixes
from dtcc.kinds.vision.stage import KERNEL, VisionStage
from dtcc.rl.closure import compile_tree
from dtcc.tasks.atari import Frame, make_env, run_episode

__all__ = ["PairJob", "PairResult", "PairWorker", "pipeline_act"]


@dataclass(frozen=True, slots=True)
class PairJob:
    """One pair's evaluation."""

    kernels: tuple[int, ...]
    """k x 5 x 5 x 3 kernel integers, flattened."""
    tree: Tree
    seeds: tuple[int, ...]
    max_steps: int | None


@dataclass(frozen=True, slots=True)
class PairResult:
    """Mean return over the job's episodes, and the steps they took."""

    score: float
    returns: tuple[float, ...]
    steps: int


def stage_of(kernels: tuple[int, ...]) -> VisionStage:
    """The stage whose kernels a job carries."""
    q = np.asarray(kernels, dtype=np.int64).reshape(-1, KERNEL, KERNEL, 3)
    return VisionStage(q)


class PipelineAct:
    """frame -> action for one pipeline; ``reset`` starts a new episode's scanner."""

    def __init__(self, stage: VisionStage, tree: Tree) -> None:
        self.stage, self.fn, self.actions = stage, compile_tree(tree), tree_actions(tree)
        self.scanner: Any = None

    def reset(self, frame: Frame) -> None:
        """The episode's first frame becomes the scanner's background."""
        self.scanner = self.stage.scanner(frame)

    def __call__(self, frame: Frame) -> int:
        if self.scanner is None:
            self.reset(frame)
        return self.actions[self.fn(self.scanner.coordinates(frame))]


def pipeline_act(stage: VisionStage, tree: Tree) -> PipelineAct:
    """A pipeline as a frame -> action function."""
    return PipelineAct(stage, tree)


class PairWorker:
    """What each worker process holds: one environment of the run's task.

    In ``NoFrameskip`` games it also keeps the episodes it played
    (:class:`~dtcc.kinds.vision.prefix.PrefixCache`), so an evaluation that begins with the
    actions of an earlier one is not emulated again; ``share_prefixes=False`` emulates
    every step (the same results, exactly).
    """

    def __init__(self, env_id: str, share_prefixes: bool = True) -> None:
        self.env = make_env(env_id)
        self.cache = (PrefixCache(self.env) if share_prefixes and shares_prefixes(env_id)
                      else None)

    def close(self) -> None:
        """Release the environment."""
        self.env.close()

    def __call__(self, job: PairJob) -> PairResult:
        """Play the job's episodes with its pipeline."""
        act = pipeline_act(stage_of(job.kernels), job.tree)
        returns: list[float] = []
        steps = 0
        for seed in job.seeds:
            act.scanner = None
            if self.cache is not None:
                total, n = self.cache.play(act, seed, job.max_steps)
            else:
                total, n = run_episode(self.env, act, seed, job.max_steps)
            returns.append(total)
            steps += n
        return PairResult(statistics.fmean(returns), tuple(returns), steps)
