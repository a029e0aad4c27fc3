"""After a vision run: the best pair tested, written as ``best.policy.json``, and figures.

``simplified.policy.json`` is the same pipeline with the tree's provably dead branches
removed and equal sibling leaves merged (the same decisions on every coordinate vector).

``fitness.png`` draws the best pair's score per generation and the best ever;
``evaluations.png`` is Figure 5.5's right half: cumulative evaluations with clustering
against the pairs that would have been evaluated without it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from dtcc.curves import BLUE, CYAN, GREY, ORANGE, Curve, curves_png
from dtcc.ir.nodes import Tree
from dtcc.kinds.vision.behaviour import tree_actions
from dtcc.kinds.vision.config import VisionConfig
from dtcc.kinds.vision.evaluate import stage_of
from dtcc.kinds.vision.pipeline import make_policy
from dtcc.kinds.vision.run import BestPair
from dtcc.kinds.vision.testing import pipeline_returns, summary
from dtcc.passes import deadcode, merge
from dtcc.policy import Policy
from dtcc.rl.closure import compile_tree
from dtcc.run import LogRows, RunDir
from dtcc.tasks.atari import action_names, atari_task, make_env

__all__ = ["evaluations_plot", "finish_pipeline", "fitness_figure", "simplified"]


def fitness_figure(path: str | os.PathLike[str], rows: LogRows, title: str) -> Path:
    """Figure 5.5's left half: best pair score per generation, best ever, mean tree fitness."""
    gens = [int(r["generation"]) for r in rows]
    curves = [Curve("best ever", [r["best_ever"] for r in rows], BLUE, 2.0),
              Curve("best this generation", [r["best"] for r in rows], CYAN),
              Curve("mean tree fitness (max over pairs)", [r["mean_tree"] for r in rows],
                    ORANGE, 1.0)]
    return curves_png(path, gens, curves, title=title, ylabel="mean episode return")


def evaluations_plot(path: str | os.PathLike[str], rows: LogRows, title: str) -> Path:
    """Cumulative evaluations with and without clustering, per generation."""
    gens = [int(r["generation"]) for r in rows]
    done, pairs, total_e, total_p = [], [], 0, 0
    for r in rows:
        total_e += int(r["evaluations"])
        total_p += int(r["pairs"])
        done.append(total_e)
        pairs.append(total_p)
    curves = [Curve("without clustering", pairs, GREY, dashed=True),
              Curve("with DBSCAN clustering", done, BLUE, 2.0)]
    saved = 1 - total_e / total_p if total_p else 0.0
    return curves_png(path, gens, curves, title=f"{title}: {saved:.0%} of evaluations saved",
                      ylabel="cumulative evaluations")


def simplified(tree: Tree, out: int, n_inputs: int) -> Tree:
    """The tree without provably dead branches, equal sibling leaves merged.

    Thesis 5.3.1 simplified its trees by hand, deleting the conditions that always have the
    same truth value; here ``deadcode`` proves them so over [0, out - 1] per coordinate.
    Checked on 20 000 random coordinate vectors: it must decide exactly as ``tree``.
    """
    simple = merge(deadcode(tree, [(0.0, float(out - 1))] * n_inputs))
    samples = np.random.default_rng(0).integers(0, out, size=(20_000, n_inputs))
    one, two = compile_tree(tree), compile_tree(simple)
    a, b = tree_actions(tree), tree_actions(simple)
    for row in samples.tolist():
        if a[one(tuple(row))] != b[two(tuple(row))]:
            raise AssertionError("simplification changed a decision")  # a bug, not input
    return simple


def finish_pipeline(config: VisionConfig, run_dir: RunDir, best: BestPair, rows: LogRows,
                    command: str) -> Policy:
    """Test the best pair, write its policy and the run's figures; the policy."""
    stage = stage_of(best.kernels)
    env_id = config.task.env
    returns = pipeline_returns(stage, best.tree, env_id, config.test.episodes, config.run.seed,
                               config.test.max_steps or None)
    test = summary(returns)
    env = make_env(env_id)
    names = action_names(env, atari_task(env_id).n_actions)
    env.close()
    metrics: dict[str, Any] = {"train_mean": best.score, "test_mean": test["mean"],
                               "test_std": test["std"], "test_min": test["min"],
                               "test_max": test["max"], "test_episodes": test["episodes"]}
    provenance = {"seed": config.run.seed, "generation": best.generation, "command": command}
    policy = make_policy(stage, best.tree, env_id, names, metrics, provenance)
    policy.save(run_dir.policy)
    simple = simplified(best.tree, stage.out, 2 * stage.k)
    make_policy(stage, simple, env_id, names, metrics,
                {**provenance, "passes": ["deadcode", "merge"]}).save(run_dir.simplified)
    fitness_figure(run_dir.plot, rows, env_id)
    evaluations_plot(run_dir.file("evaluations.png"), rows, env_id)
    return policy
