"""Pipeline evaluation speed against bare ALE stepping, in the same run.

    python benchmarks/vision_speed.py

For each game (NoFrameskip-v4): ``--steps`` steps of bare stepping (pre-drawn random
actions), then the same number of steps where a random two-kernel pipeline (a seeded
CMA-ES-like genome and a depth-4 GP tree) picks every action from the raw frame, exactly as
a fitness evaluation does; and the stage alone on every 10th frame of that run (a scanner
updates from the previous frame it saw, so these gaps cost more than consecutive frames).
Also ``ale_py``'s threaded ``AtariVectorEnv`` with its defaults overridden to the thesis' setup (RGB
210 x 160, no frame stack, frame skip 1, no max-pooling, no no-op starts, no reward
clipping, no fire reset): bare steps per second over ``--vector-envs`` environments on one
thread. Per game, the two sides alternate in ``--rounds`` rounds and are timed in process
CPU time (ALE steps on the calling thread; CPU time is robust when other jobs share the
cores), after one untimed pipeline step that loads the numba scanner, as a worker does
once. The vector environment's figure is wall time (it runs its own thread).

Prefix sharing (``dtcc.kinds.vision.prefix``): the first ``--prefix-generations``
generations of each quick config (examples/quick/*.toml, seed 0: the run's own searches
and jobs), every job evaluated by a worker that shares prefixes and by one that emulates
every step, alternately, their results asserted identical; the share of the played steps
that were not emulated, and the two workers' CPU time. The last line ends with
``prefix_saved=``: that share over the three games' jobs. Writes ``vision_speed.json``
(``--write``: the tracked copy).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from typing import Any

import numpy as np
from results_io import ROOT, add_write_flag, save

from dtcc.kinds.vision.config import load_vision_config
from dtcc.kinds.vision.evaluate import PairJob, PairResult, PairWorker, pipeline_act
from dtcc.kinds.vision.gp import GPParams, random_tree
from dtcc.kinds.vision.run import build
from dtcc.kinds.vision.stage import VisionStage, quantise
from dtcc.run.executor import SerialExecutor
from dtcc.tasks.atari import atari_task, make_env, reset_episode

GAMES = ("PongNoFrameskip-v4", "BowlingNoFrameskip-v4", "BoxingNoFrameskip-v4")
CLOCK = time.process_time


def _bare(env: Any, actions: np.ndarray) -> float:
    reset_episode(env, 0)
    start = CLOCK()
    for a in actions.tolist():
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            reset_episode(env, 0)
    return CLOCK() - start


def _pipeline(env: Any, act: Any, steps: int) -> tuple[float, list[np.ndarray]]:
    frame = reset_episode(env, 0)
    kept: list[np.ndarray] = []
    start = CLOCK()
    for i in range(steps):
        frame, _, term, trunc, _ = env.step(act(frame))
        if i % 10 == 0:
            kept.append(frame)
        if term or trunc:
            frame = reset_episode(env, 0)
            act.scanner = None
    return CLOCK() - start, kept


def measure(game: str, steps: int, seed: int, rounds: int) -> dict[str, Any]:
    task = atari_task(game)
    rng = np.random.default_rng(seed)
    stage = VisionStage(quantise(rng.normal(0, 0.1, 150), 2))
    tree = random_tree(rng, GPParams(n_inputs=4, n_actions=task.n_actions), full=True)
    env = make_env(game)
    act = pipeline_act(stage, tree)
    act(reset_episode(env, 0))  # loads the compiled scanner: once per process, untimed
    bare = piped = 0.0
    frames: list[np.ndarray] = []
    for _ in range(rounds):
        bare += _bare(env, rng.integers(task.n_actions, size=steps // rounds))
        act.scanner = None
        seconds, kept = _pipeline(env, act, steps // rounds)
        piped, frames = piped + seconds, frames + kept
    steps = steps // rounds * rounds
    env.close()
    scanner = stage.scanner(frames[0])
    start = CLOCK()
    for f in frames:
        scanner.coordinates(f)
    stage_seconds = (CLOCK() - start) / len(frames)
    return {"game": game, "steps": steps, "bare_steps_per_s": round(steps / bare, 1),
            "pipeline_steps_per_s": round(steps / piped, 1),
            "pipeline_over_bare": round(piped / bare, 3),
            "stage_ms_per_frame": round(1000 * stage_seconds, 4)}


def vector(game: str, steps: int, envs: int) -> dict[str, Any]:
    try:
        from ale_py import AtariVectorEnv
    except ImportError as exc:
        return {"error": str(exc)}
    name = game.split("NoFrameskip")[0].lower()
    env = AtariVectorEnv(name, envs, num_threads=1, img_height=210, img_width=160,
                         grayscale=False, stack_num=1, frameskip=1, maxpool=False,
                         noop_max=0, reward_clipping=False, use_fire_reset=False,
                         repeat_action_probability=0.0)
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    for _ in range(steps // envs):
        obs, *_ = env.step(rng.integers(4, size=envs))
    seconds = time.perf_counter() - start
    env.close()
    return {"envs": envs, "observation_shape": list(obs.shape),
            "bare_steps_per_s": round((steps // envs) * envs / seconds, 1)}


class Compared:
    """Each job on a worker that shares prefixes and on one that does not: equal results."""

    def __init__(self, env_id: str) -> None:
        self.shared, self.plain = PairWorker(env_id), PairWorker(env_id, share_prefixes=False)
        self.seconds = {"shared": 0.0, "plain": 0.0}
        self.jobs = 0

    def __call__(self, job: PairJob) -> PairResult:
        start = CLOCK()
        plain = self.plain(job)
        middle = CLOCK()
        shared = self.shared(job)
        self.seconds["plain"] += middle - start
        self.seconds["shared"] += CLOCK() - middle
        if shared != plain:
            raise SystemExit(f"prefix sharing changed a result: {shared} != {plain}")
        self.jobs += 1
        return plain

    def close(self) -> None:
        """Release both environments."""
        self.shared.close()
        self.plain.close()


def prefix(game: str, generations: int) -> dict[str, Any]:
    """The first ``generations`` of a quick run, each job compared (module docstring)."""
    path = ROOT / "examples" / "quick" / f"{game}.toml"
    config = load_vision_config(path)
    config = replace(config, run=replace(config.run, generations=generations - 1))
    steps = build(config, None)
    executor = SerialExecutor(Compared, (config.task.env,))
    for _ in range(generations):
        steps.step(executor, lambda n: None)
    worker = executor._worker
    assert isinstance(worker, Compared)
    executor.shutdown()
    cache = worker.shared.cache
    return {"config": str(path.relative_to(ROOT)), "generations": generations,
            "evaluations": worker.jobs, "results_identical": True,
            "steps_played": cache.played, "steps_emulated": cache.emulated,
            "prefix_saved": round(cache.saved(), 4),
            "shared_cpu_s": round(worker.seconds["shared"], 2),
            "plain_cpu_s": round(worker.seconds["plain"], 2),
            "shared_over_plain": round(worker.seconds["shared"] / worker.seconds["plain"], 3)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--vector-envs", type=int, default=4)
    parser.add_argument("--rounds", type=int, default=3, help="alternations per game")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--prefix-generations", type=int, default=4,
                        help="generations of each quick run whose jobs are compared")
    add_write_flag(parser)
    args = parser.parse_args()
    rows = [measure(game, args.steps, args.seed, args.rounds) for game in GAMES]
    for row in rows:
        print(json.dumps(row))
    vec = vector(GAMES[0], args.steps, args.vector_envs)
    print(json.dumps({"vector": vec}))
    shared = {game: prefix(game, args.prefix_generations) for game in ("pong", "bowling",
                                                                       "boxing")}
    for game, row in shared.items():
        print(json.dumps({game: row}))
    played = sum(r["steps_played"] for r in shared.values())
    saved = 1 - sum(r["steps_emulated"] for r in shared.values()) / played
    save("vision_speed.json", {"games": rows, "clock": "cpu", "rounds": args.rounds,
                               "vector_env_pong": vec, "prefix_sharing": shared,
                               "prefix_saved": round(saved, 4)}, args.write)
    ratios = "/".join(f"{r['pipeline_over_bare']:.2f}" for r in rows)
    games = " ".join(f"{g} {r['prefix_saved']:.0%}" for g, r in shared.items())
    print(f"pipeline_over_bare={ratios} (pong/bowling/boxing); steps not emulated: {games}; "
          f"prefix_saved={saved:.3f}")


if __name__ == "__main__":
    main()
