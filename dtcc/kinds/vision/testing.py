"""Testing a pipeline on unseen episodes, and the random-action baseline on the same seeds.

Test episode ``i`` of ``--seed s`` resets ALE with the ``i``-th word of
``SeedSequence(s, spawn_key=(6,))`` — a stream no evolution episode draws from (those are
keyed ``(3, g)``). The baseline plays the same resets with uniformly random actions among
the task's first ``n_actions``, so the two rows of a report differ only by the policy.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable
from typing import Any

from dtcc.ir.nodes import Tree
from dtcc.kinds.vision.evaluate import pipeline_act
from dtcc.kinds.vision.run import episode_seeds
from dtcc.kinds.vision.stage import VisionStage
from dtcc.run.seeds import generator
from dtcc.tasks.atari import Frame, atari_task, make_env, run_episode

__all__ = ["baseline_returns", "pipeline_returns", "summary"]


def _play(env_id: str, make_act: Callable[[int], Callable[[Frame], int]], episodes: int,
          seed: int, max_steps: int | None) -> list[float]:
    env = make_env(env_id)
    try:
        return [run_episode(env, make_act(i), s, max_steps)[0]
                for i, s in enumerate(episode_seeds(seed, "vision_test", episodes))]
    finally:
        env.close()


def pipeline_returns(stage: VisionStage, tree: Tree, env_id: str, episodes: int, seed: int,
                     max_steps: int | None = None) -> list[float]:
    """Returns of the pipeline on the test episodes."""
    return _play(env_id, lambda i: pipeline_act(stage, tree), episodes, seed, max_steps)


def baseline_returns(env_id: str, episodes: int, seed: int,
                     max_steps: int | None = None) -> list[float]:
    """Returns of uniformly random actions on the same test episodes."""
    n = atari_task(env_id).n_actions

    def make_act(i: int) -> Callable[[Frame], int]:
        draw = generator(seed, "vision_test", 1, i)
        return lambda frame: int(draw.integers(n))

    return _play(env_id, make_act, episodes, seed, max_steps)


def summary(returns: list[float]) -> dict[str, Any]:
    """Table 5.2's figures: mean, std (population), min (worst), max (best), episodes."""
    return {"mean": statistics.fmean(returns), "std": statistics.pstdev(returns),
            "min": min(returns), "max": max(returns), "episodes": len(returns)}
