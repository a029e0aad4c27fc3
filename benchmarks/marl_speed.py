"""Agent-steps per second of the team training loop against bare magent2 random stepping.

In one process, rounds alternate between (a) Battlefield stepped with uniformly random
actions for all 24 agents (the bare cost: the environment and the action dict) and (b)
dtcc's training loop: 12 blue trees sampled from grammars/battlefield.bnf, the 34-feature
stage on the raw observations, tree walks and IQL updates for every blue agent, red random.
Both are timed in process CPU time (robust when other jobs share the cores; magent2 steps
on the calling thread), after one warm-up episode of the loop (it loads the numba feature
kernel once per process, as a run does before its first generation). The ratio of the two
costs per agent-step is the loop's overhead; with it, the wall time
of a full Table 6.3 run (41 generations × 60 teams × 400 episodes of 500 steps) is
estimated for one core and for 16 (60 team evaluations per generation on 16 workers: four
rounds). Writes benchmarks/results/marl_speed.json (scratch copy unless --write).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from results_io import add_write_flag, save

from dtcc.grammar import load
from dtcc.kinds.team.evaluate import TeamEvaluator, TeamJob
from dtcc.kinds.team.iql import IQLParams
from dtcc.resources import grammar_path
from dtcc.tasks.battlefield import get_task
from dtcc.tasks.battlefield_features import battlefield_features

CLOCK = time.process_time


def bare(episodes: int, seed: int) -> tuple[float, int]:
    """Seconds and agent-steps of random stepping."""
    task = get_task("battlefield")
    env = task.make_env()
    rng = np.random.default_rng(seed)
    steps = 0
    start = CLOCK()
    for e in range(episodes):
        env.reset(seed=seed + e)
        while env.agents:
            actions = {a: int(rng.integers(21)) for a in env.agents}
            steps += len(actions)
            env.step(actions)
    seconds = CLOCK() - start
    env.close()
    return seconds, steps


def trees(seed: int, count: int) -> tuple[str, ...]:
    """``count`` phenotypes of the battlefield grammar with 3 to 12 splits."""
    grammar = load(grammar_path("battlefield.bnf"), bindings={"n_inputs": 34, "n_actions": 21})
    rng = np.random.default_rng(seed)
    found: list[str] = []
    while len(found) < count:
        mapping = grammar.map(rng.integers(0, 10_000, size=500))
        if mapping is not None and 3 <= mapping.phenotype.count("if ") <= 12:
            found.append(mapping.phenotype)
    return tuple(found)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--episodes", type=int, default=4, help="episodes per round and side")
    parser.add_argument("--rounds", type=int, default=3)
    add_write_flag(parser)
    args = parser.parse_args()
    evaluator = TeamEvaluator("battlefield", 500, IQLParams())
    team = trees(0, 12)
    evaluator(TeamJob(team, np.random.SeedSequence(10_000), 1))  # warm-up, not timed
    bare_s = bare_n = loop_s = loop_n = 0.0
    for r in range(args.rounds):
        s, n = bare(args.episodes, 100 * r)
        bare_s, bare_n = bare_s + s, bare_n + n
        start = CLOCK()
        result = evaluator(TeamJob(team, np.random.SeedSequence(r), args.episodes))
        loop_s += CLOCK() - start
        loop_n += result.agent_steps
    evaluator.close()
    obs = np.random.default_rng(0).random((12, 13, 13, 9)).astype(np.float32)
    counts = np.full(12, 12)
    start = CLOCK()
    for _ in range(500):
        battlefield_features(obs, counts, counts)
    features_us = (CLOCK() - start) / 500 * 1e6
    bare_rate, loop_rate = bare_n / bare_s, loop_n / loop_s
    episode_s = 500 * 24 / loop_rate
    full_episodes = 41 * 60 * 400
    data = {"episodes_per_side": args.episodes * args.rounds, "clock": "cpu",
            "trees": list(team),
            "bare_agent_steps_per_s": round(bare_rate), "loop_agent_steps_per_s": round(loop_rate),
            "cost_ratio": round(bare_rate / loop_rate, 3),
            "features_us_per_step_12_agents": round(features_us, 1),
            "seconds_per_500_step_episode": round(episode_s, 3),
            "full_run_episodes": full_episodes,
            "full_run_hours_1_core": round(full_episodes * episode_s / 3600, 1),
            "full_run_hours_16_cores": round(41 * math.ceil(60 / 16) * 400 * episode_s / 3600,
                                             1)}
    save("marl_speed.json", data, args.write)
    print({k: v for k, v in data.items() if k != "trees"})


if __name__ == "__main__":
    main()
