"""Pipeline evaluation speed against bare ALE stepping, in the same run.

    python benchmarks/vision_speed.py

For each game (NoFrameskip-v4): ``--steps`` steps of bare stepping (pre-drawn random
actions), then the same number of steps where a random two-kernel pipeline (a seeded
CMA-ES-like genome and a depth-4 GP tree) picks every action from the raw frame, exactly as
a fitness evaluation does; and the stage alone on recorded frames. Also ``ale_py``'s
threaded ``AtariVectorEnv`` with its defaults overridden to the thesis' setup (RGB
210 x 160, no frame stack, frame skip 1, no max-pooling, no no-op starts, no reward
clipping, no fire reset): bare steps per second over ``--vector-envs`` environments on one
thread. Writes ``vision_speed.json`` (``--write``: the tracked copy).
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np
from results_io import add_write_flag, save

from dtcc.vision.atari import atari_task, make_env, reset_episode
from dtcc.vision.evaluate import pipeline_act
from dtcc.vision.gp import GPParams, random_tree
from dtcc.vision.stage import VisionStage, quantise

GAMES = ("PongNoFrameskip-v4", "BowlingNoFrameskip-v4", "BoxingNoFrameskip-v4")


def _bare(env: Any, actions: np.ndarray) -> float:
    reset_episode(env, 0)
    start = time.perf_counter()
    for a in actions.tolist():
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            reset_episode(env, 0)
    return time.perf_counter() - start


def _pipeline(env: Any, act: Any, steps: int) -> tuple[float, list[np.ndarray]]:
    frame = reset_episode(env, 0)
    kept: list[np.ndarray] = []
    start = time.perf_counter()
    for i in range(steps):
        frame, _, term, trunc, _ = env.step(act(frame))
        if i % 10 == 0:
            kept.append(frame)
        if term or trunc:
            frame = reset_episode(env, 0)
            act.scanner = None
    return time.perf_counter() - start, kept


def measure(game: str, steps: int, seed: int) -> dict[str, Any]:
    task = atari_task(game)
    rng = np.random.default_rng(seed)
    stage = VisionStage(quantise(rng.normal(0, 0.1, 150), 2))
    tree = random_tree(rng, GPParams(n_inputs=4, n_actions=task.n_actions), full=True)
    env = make_env(game)
    reset_episode(env, 0)
    bare = _bare(env, rng.integers(task.n_actions, size=steps))
    piped, frames = _pipeline(env, pipeline_act(stage, tree), steps)
    env.close()
    scanner = stage.scanner(frames[0])
    start = time.perf_counter()
    for f in frames:
        scanner.coordinates(f)
    stage_seconds = (time.perf_counter() - start) / len(frames)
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--vector-envs", type=int, default=4)
    parser.add_argument("--seed", type=int, default=0)
    add_write_flag(parser)
    args = parser.parse_args()
    rows = [measure(game, args.steps, args.seed) for game in GAMES]
    for row in rows:
        print(json.dumps(row))
    vec = vector(GAMES[0], args.steps, args.vector_envs)
    print(json.dumps({"vector": vec}))
    save("vision_speed.json", {"games": rows, "vector_env_pong": vec}, args.write)


if __name__ == "__main__":
    main()
