"""The vision-pipeline run kind (thesis chapter 5): CMA-ES kernels x GP trees, paired.

Each generation CMA-ES asks for ``vision.population`` kernel sets and the tree GP for
``tree.population`` trees; DBSCAN (``dtcc.kinds.vision.behaviour``) maps each individual to the
representative that is evaluated for it; the pairing (every kernel set with every tree, the
thesis, or a few random permutations) is mapped to representative pairs, each distinct one
is evaluated once through the executor, and each individual's fitness is the *maximum* of
its pairs' mean scores (section 5.2.3). Every pair of a generation plays the same episode
seeds (common random numbers: pairs are compared on equal terms).

Randomness, under the run's ``SeedSequence(seed)``: ``(0, g)`` CMA-ES sampling,
``(1, g)`` GP variation, ``(2, g)`` the pairing, ``(3, g)`` the generation's episode seeds,
``(4,)`` the recorded behaviour episode, ``(5,)`` the trees' behaviour samples, ``(6,)``
the final test. The checkpoint holds both searches' states (CMA-ES as its told scores,
replayed: ``dtcc.kinds.vision.cmaes``), so a resumed run ends identical to an uninterrupted one.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dtcc.config import fingerprint as config_fingerprint
from dtcc.errors import DtccError
from dtcc.ir.jsonio import from_json, to_json
from dtcc.ir.nodes import Tree
from dtcc.kinds.vision.behaviour import representatives, tree_behaviour, vision_behaviour
from dtcc.kinds.vision.cmaes import CMASettings, KernelCMA
from dtcc.kinds.vision.config import VisionConfig, dump_toml
from dtcc.kinds.vision.evaluate import PairJob, PairResult, PairWorker
from dtcc.kinds.vision.gp import GPParams, TreeGP
from dtcc.kinds.vision.stage import TAPS, VisionStage, quantise
from dtcc.run import Reporter, RunDir, RunOutcome, Saved, map_jobs
from dtcc.run.plan import Plan, run_plan
from dtcc.run.seeds import generator, sequence
from dtcc.tasks.atari import Frame, atari_task, make_env, run_episode

__all__ = ["KIND", "BestPair", "VisionGenerations", "episode_seeds", "evolve_pipeline"]

KIND = "vision"


def episode_seeds(seed: int, purpose: str, n: int, *index: int) -> tuple[int, ...]:
    """``n`` reset seeds drawn from the run's seed and a named stream (``dtcc.run.seeds``)."""
    state = sequence(seed, purpose, *index).generate_state(n)
    return tuple(int(s) for s in state)


@dataclass(frozen=True)
class BestPair:
    """The best pair evaluated so far."""

    score: float
    kernels: tuple[int, ...]
    tree: Tree
    generation: int

    def to_json(self) -> dict[str, Any]:
        """Plain JSON for the checkpoint."""
        return {"score": self.score, "kernels": list(self.kernels), "tree": to_json(self.tree),
                "generation": self.generation}

    @staticmethod
    def from_json(data: Any) -> BestPair | None:
        """Inverse of ``to_json``; one clear error for a malformed checkpoint."""
        if data is None:
            return None
        try:
            return BestPair(float(data["score"]), tuple(int(v) for v in data["kernels"]),
                            from_json(data["tree"]), int(data["generation"]))
        except (KeyError, TypeError, ValueError) as exc:
            raise DtccError("checkpoint.json", f"corrupted checkpoint (best: {exc})") from None


def record_frames(config: VisionConfig) -> list[Frame]:
    """``vision_samples`` frames of one random-action episode (the vision behaviour set)."""
    env = make_env(config.task.env)
    n_actions = atari_task(config.task.env).n_actions
    draw = generator(config.run.seed, "behaviour_episode")
    frames: list[Frame] = []
    run_episode(env, lambda f: int(draw.integers(n_actions)),
                int(draw.integers(2 ** 31)), config.clustering.record_steps,
                on_frame=frames.append)
    env.close()
    count = min(config.clustering.vision_samples, len(frames))
    picked = np.sort(draw.choice(len(frames), size=count, replace=False))
    return [frames[i] for i in picked.tolist()]


def make_pairs(config: VisionConfig, n_vision: int, n_trees: int,
               generator: np.random.Generator) -> list[tuple[int, int]]:
    """Every pair (the thesis), or ``pairings`` random permutations of the larger side."""
    if config.fitness.pairing == "all":
        return [(i, j) for i in range(n_vision) for j in range(n_trees)]
    pairs: list[tuple[int, int]] = []
    size = max(n_vision, n_trees)
    for _ in range(config.fitness.pairings):
        vis = generator.permutation(size) % n_vision
        trees = generator.permutation(size) % n_trees
        pairs += [(int(v), int(t)) for v, t in zip(vis, trees, strict=True)]
    return pairs


@dataclass
class VisionGenerations:
    """CMA-ES kernels x GP trees, paired and clustered: one :meth:`step`, one generation."""

    config: VisionConfig
    cma: KernelCMA
    gp: TreeGP
    frames: list[Frame]
    samples: NDArray[np.int64]
    best: BestPair | None = None
    per_generation: int = field(init=False)

    def __post_init__(self) -> None:
        c = self.config
        self.per_generation = (c.vision.population * c.tree.population
                               if c.fitness.pairing == "all"
                               else c.fitness.pairings * max(c.vision.population,
                                                             c.tree.population))

    def done(self) -> int:
        """Generations told so far."""
        return len(self.cma.told)

    def _clusters(self, g: int, stages: list[VisionStage],
                  trees: list[Tree]) -> tuple[list[int], list[int], float, float]:
        c = self.config.clustering
        eps_v, eps_t = c.eps_vision * c.gamma ** g, c.eps_tree * c.gamma ** g
        if not c.enabled:
            return list(range(len(stages))), list(range(len(trees))), 0.0, 0.0
        n_actions = atari_task(self.config.task.env).n_actions
        vis = np.stack([vision_behaviour(s, self.frames) for s in stages])
        tre = np.stack([tree_behaviour(t, self.samples, n_actions) for t in trees])
        return (representatives(vis, eps_v, c.min_samples),
                representatives(tre, eps_t, c.min_samples), eps_v, eps_t)

    def step(self, executor: Executor, on_result: Callable[[int], None]) -> dict[str, Any]:
        """Ask both, cluster, pair, evaluate the distinct representative pairs, tell both."""
        cfg, g = self.config, self.done()
        seed = cfg.run.seed
        genomes = self.cma.ask(generator(seed, "cma", g))
        trees = self.gp.ask(generator(seed, "gp", g))
        kernels = [quantise(x, cfg.vision.kernels) for x in genomes]
        stages = [VisionStage(q) for q in kernels]
        vis_rep, tree_rep, eps_v, eps_t = self._clusters(g, stages, trees)
        pairs = make_pairs(cfg, len(stages), len(trees), generator(seed, "vision_pairing", g))
        distinct = list(dict.fromkeys((vis_rep[i], tree_rep[j]) for i, j in pairs))
        seeds = episode_seeds(seed, "vision_episodes", cfg.fitness.episodes, g)
        jobs = [PairJob(tuple(kernels[v].reshape(-1).tolist()), trees[t], seeds,
                        cfg.train_cap) for v, t in distinct]
        results: list[PairResult] = map_jobs(executor, jobs, on_result=on_result)
        score = {key: r.score for key, r in zip(distinct, results, strict=True)}
        vis_fit = [-np.inf] * len(stages)
        tree_fit = [-np.inf] * len(trees)
        for i, j in pairs:
            s = score[(vis_rep[i], tree_rep[j])]
            vis_fit[i], tree_fit[j] = max(vis_fit[i], s), max(tree_fit[j], s)
        self.cma.tell(vis_fit)
        self.gp.tell(tree_fit)
        for (v, t), r in zip(distinct, results, strict=True):
            if self.best is None or r.score > self.best.score:
                self.best = BestPair(r.score, jobs[distinct.index((v, t))].kernels, trees[t], g)
        return {"best": max(score.values()), "best_ever": self.best.score if self.best else 0.0,
                "mean_vision": float(np.mean(vis_fit)), "mean_tree": float(np.mean(tree_fit)),
                "pairs": len(pairs), "evaluations": len(distinct),
                "saved_share": 1.0 - len(distinct) / len(pairs),
                "eps_vision": eps_v, "eps_tree": eps_t,
                "env_steps": sum(r.steps for r in results)}

    def state(self) -> dict[str, Any]:
        """Both searches' states and the best pair."""
        return {"cma": self.cma.state(), "gp": self.gp.state(),
                "best": None if self.best is None else self.best.to_json()}

    def summary(self, row: dict[str, Any]) -> str:
        """Best of the generation, best ever, evaluations saved."""
        return (f"best {row['best']:.2f}  ever {row['best_ever']:.2f}  "
                f"evaluated {row['evaluations']}/{row['pairs']}")


def gp_params(config: VisionConfig) -> GPParams:
    """The tree GP's parameters from the config and the task."""
    t = config.tree
    out = VisionStage(np.zeros((1, 5, 5, 3), dtype=np.int64)).out
    return GPParams(t.population, t.max_depth, t.condition_depth, t.tournament, t.elites,
                    2 * config.vision.kernels, atari_task(config.task.env).n_actions,
                    float(out))


def build(config: VisionConfig, saved: Saved | None) -> VisionGenerations:
    """A new run's searches, or the saved ones (CMA-ES replayed)."""
    dim, v = config.vision.kernels * TAPS, config.vision
    frames = record_frames(config)
    high = VisionStage(np.zeros((1, 5, 5, 3), dtype=np.int64)).out
    samples = generator(config.run.seed, "behaviour_samples").integers(
        0, high, size=(config.clustering.tree_samples, 2 * config.vision.kernels))
    if saved is None:
        return VisionGenerations(config, KernelCMA(dim, v.population, v.sigma),
                                 TreeGP(gp_params(config)), frames, samples)
    settings = CMASettings(dim, v.population, v.sigma,
                           lambda g: generator(config.run.seed, "cma", g))
    cma = KernelCMA.from_state(settings, saved.part("cma"))
    gp = TreeGP.from_state(gp_params(config), saved.part("gp"))
    return VisionGenerations(config, cma, gp, frames, samples,
                             BestPair.from_json(saved.state.get("best")))


def fingerprint(config: VisionConfig) -> str:
    """The identity a checkpoint records (``dtcc.config.fingerprint``)."""
    return config_fingerprint(config, dump_toml)


def evolve_pipeline(config: VisionConfig, run_dir: RunDir, *, resume: bool = False,
                    force: bool = False, reporter: Reporter | None = None,
                    clock: Callable[[], float] = time.monotonic) -> RunOutcome[BestPair]:
    """Run (or resume) a vision-pipeline co-evolution into ``run_dir``."""
    plan = Plan(KIND, dump_toml(config), fingerprint(config), config.run.generations,
                config.run.workers, lambda saved: build(config, saved), PairWorker,
                (config.task.env,))
    return run_plan(plan, run_dir, resume=resume, force=force, reporter=reporter, clock=clock)
