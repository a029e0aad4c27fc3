"""Robustness of a policy: test score under observation noise, and over a long horizon.

The noise curve (thesis Figure 3.13) re-runs the greedy test on the same seeded episodes
for each σ of additive Gaussian observation noise, through the same evaluator as
``dtcc test``. The long horizon (Figures 3.11–3.12) lifts the environment's time limit to
``N`` steps (CartPole for 10⁴) and reports the returns and, for the first episode, the
distance of the state from the equilibrium ``0`` at every step.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from dtcc.emit import resolve
from dtcc.ir.execute import act
from dtcc.plots import new_figure, save_figure
from dtcc.policy import Policy
from dtcc.rl.scoring import test_policy
from dtcc.tasks import TaskSpec

__all__ = ["Horizon", "NoisePoint", "horizon", "horizon_plot", "noise_curve", "noise_plot",
           "parse_sigmas"]


@dataclass(frozen=True)
class NoisePoint:
    """The greedy test score at one noise level."""

    sigma: float
    mean: float
    std: float
    episodes: int
    solved_share: float | None

    def to_json(self) -> dict[str, Any]:
        """Plain data, also what the policy file records under ``metrics.robustness``."""
        return asdict(self)


def parse_sigmas(text: str) -> list[float]:
    """``"0,0.01,0.02"`` as σ values (each finite and >= 0), in the given order.

    Raises:
        ValueError: a value is not a number, negative or not finite.
    """
    values = [float(part) for part in text.split(",") if part.strip()]
    if not values or any(not math.isfinite(v) or v < 0 for v in values):
        raise ValueError(f"{text!r}: give σ values >= 0 separated by commas")
    return values


def noise_curve(policy: Policy, task: TaskSpec, sigmas: Sequence[float], episodes: int,
                seed: int) -> list[NoisePoint]:
    """The test score per σ, every σ on the same seeded test episodes."""
    points = []
    for sigma in sigmas:
        result = test_policy(policy, task, episodes, seed, sigma)
        share = result.solved_share if math.isfinite(task.solve_threshold) else None
        points.append(NoisePoint(float(sigma), result.mean, result.std, len(result.returns),
                                 share))
    return points


@dataclass(frozen=True)
class Horizon:
    """Returns over ``steps``-long episodes and the first episode's distance from 0."""

    steps: int
    returns: tuple[float, ...]
    distance: tuple[float, ...]

    def to_json(self) -> dict[str, Any]:
        """The summary the policy file records under ``metrics.horizon``."""
        mean = sum(self.returns) / len(self.returns)
        std = math.sqrt(sum((r - mean) ** 2 for r in self.returns) / len(self.returns))
        return {"steps": self.steps, "mean": mean, "std": std, "min": min(self.returns),
                "episodes": len(self.returns)}


def long_task(task: TaskSpec, steps: int) -> TaskSpec:
    """The task with its time limit at ``steps`` (gymnasium's ``max_episode_steps``)."""
    kwargs = tuple((k, v) for k, v in task.env_kwargs if k != "max_episode_steps")
    scale = steps / task.max_episode_steps if task.max_episode_steps else 1.0
    return replace(task, max_episode_steps=steps, solve_threshold=task.solve_threshold * scale,
                   env_kwargs=(*kwargs, ("max_episode_steps", steps)))


def horizon(policy: Policy, task: TaskSpec, steps: int, episodes: int, seed: int) -> Horizon:
    """Greedy episodes of up to ``steps`` steps; the first one's trajectory is recorded."""
    longer = long_task(task, steps)
    result = test_policy(policy, longer, episodes, seed)
    return Horizon(steps, tuple(result.returns), _distance(policy, longer, seed))


def _distance(policy: Policy, task: TaskSpec, seed: int) -> tuple[float, ...]:
    """‖observation‖ per step of one greedy episode run through the reference semantics."""
    program = resolve(policy)
    env = task.make()
    found: list[float] = []
    try:
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            values = [float(v) for v in obs]
            found.append(math.sqrt(sum(v * v for v in values)))
            obs, _, terminated, truncated, _ = env.step(act(program, values))
            done = bool(terminated or truncated)
    finally:
        env.close()
    return tuple(found)


def noise_plot(path: str | os.PathLike[str], points: Sequence[NoisePoint], title: str,
               threshold: float | None) -> Path:
    """Test score ± std against σ (the thesis' Figure 3.13), written atomically."""
    fig, ax = new_figure((6, 3.6), 110)
    sigmas = [p.sigma for p in points]
    means = [p.mean for p in points]
    ax.errorbar(sigmas, means, yerr=[p.std for p in points], marker="o", capsize=3)
    if threshold is not None:
        ax.axhline(threshold, color="tab:green", linestyle="--", linewidth=1, label="solved")
        ax.legend(loc="lower left")
    ax.set_xlabel("σ of additive Gaussian observation noise")
    ax.set_ylabel("test score (mean return)")
    ax.set_title(title, fontsize="medium")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)


def horizon_plot(path: str | os.PathLike[str], result: Horizon, title: str) -> Path:
    """Returns as a box plot (Figure 3.11) and the distance from 0 per step (Figure 3.12)."""
    fig, (left, right) = new_figure((9, 3.6), 110, 1, 2, gridspec_kw={"width_ratios": [1, 3]})
    left.boxplot(list(result.returns))
    left.set_ylabel(f"return over {result.steps} steps")
    left.set_xticks([])
    right.plot(range(len(result.distance)), result.distance, linewidth=0.8)
    right.set_xlabel("step (first episode)")
    right.set_ylabel("distance from equilibrium ‖s‖")
    right.grid(alpha=0.3)
    fig.suptitle(title, fontsize="medium")
    fig.tight_layout()
    return save_figure(fig, path)
