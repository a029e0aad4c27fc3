"""Battlefield's cost per game step: the PettingZoo backend, the native one, bare magent2.

In one process, on the same episodes, timed in process CPU time (robust when other jobs
share the cores; magent2 steps on the calling thread, ``OMP_NUM_THREADS=1``), each round
measures:

(a) the PettingZoo backend: one team evaluation (``TeamEvaluator``) of 12 blue trees of
    3–12 splits sampled from grammars/battlefield.bnf, learning on: the 34-feature stage on
    the raw observations, tree walks and IQL updates for every blue agent, red random;
(b) the native backend (``NativeTeamEvaluator``): the same job in one numba call, the
    same numbers (asserted here), repeated ``--repeat`` times to be long enough to time;
(c) magent2's ``GridWorld`` stepped directly, replaying the actions (a) recorded in the
    same episodes: ``set_action`` for both groups, ``step``, the observations, rewards and
    alive flags, ``clear_dead`` — the environment's own cost with observations, no learning;
(d) bare PettingZoo with uniformly random actions (the environment with its action dict).

Each side's cost per game step is the median over the rounds; the speed-ups are ratios of
those medians. After one untimed warm-up (numba's kernels load once per process, as a run
does before its first generation). From the per-episode costs, the wall time of a full
Table 6.3 run (41 generations × 60 teams × 400 episodes of 500 steps) on each backend, on
one core and on 16 (60 team evaluations per generation on 16 workers: four rounds). Writes
benchmarks/results/marl_speed.json (scratch copy unless --write); the last line printed is
``native_speedup=<× PettingZoo backend> vs_gridworld=<× GridWorld with observations>``.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from typing import Any

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before magent2 loads: one reproducible thread

import numpy as np  # noqa: E402
from results_io import add_write_flag, save  # noqa: E402

from dtcc.grammar import load  # noqa: E402
from dtcc.kinds.team.evaluate import TeamEvaluator, TeamJob  # noqa: E402
from dtcc.kinds.team.iql import IQLParams  # noqa: E402
from dtcc.kinds.team.native.evaluate import NativeTeamEvaluator  # noqa: E402
from dtcc.resources import grammar_path  # noqa: E402
from dtcc.tasks.battlefield import get_task  # noqa: E402
from dtcc.tasks.battlefield_features import battlefield_features  # noqa: E402

CLOCK = time.process_time


class Recorder:
    """A parallel env that keeps every reset seed and the step's actions, group by group."""

    def __init__(self, env: Any) -> None:
        self.inner = env
        self.episodes: list[tuple[int, list[tuple[Any, Any]]]] = []

    @property
    def agents(self) -> Any:
        """The live agents (run_episode's loop condition)."""
        return self.inner.agents

    def reset(self, seed: int) -> Any:
        """Reset and open a new episode's record."""
        self.episodes.append((seed, []))
        return self.inner.reset(seed=seed)

    def step(self, actions: dict[str, int]) -> Any:
        """Record the actions as GridWorld takes them: live agents of each group in order."""
        live = self.inner.agents
        red, blue = (np.array([actions[a] for a in live if a.startswith(side)], np.int32)
                     for side in ("red", "blue"))
        self.episodes[-1][1].append((red, blue))
        return self.inner.step(actions)

    def close(self) -> None:
        """Close the environment."""
        self.inner.close()


def gridworld(env: Any, episodes: list[tuple[int, list[tuple[Any, Any]]]]) -> float:
    """Seconds of replaying the recorded episodes on magent2's GridWorld directly."""
    grid = env.env
    handles = grid.get_handles()
    start = CLOCK()
    for seed, steps in episodes:
        env.reset(seed=seed)
        for red, blue in steps:
            grid.set_action(handles[0], red)
            grid.set_action(handles[1], blue)
            grid.step()
            for h in handles:
                grid.get_observation(h)
                grid.get_reward(h)
                grid.get_alive(h)
            grid.clear_dead()
    return float(CLOCK() - start)


def bare(episodes: int, seed: int) -> tuple[float, int, int]:
    """Seconds, game steps and agent-steps of PettingZoo with random actions."""
    task = get_task("battlefield")
    env = task.make_env()
    rng = np.random.default_rng(seed)
    steps = agent_steps = 0
    start = CLOCK()
    for e in range(episodes):
        env.reset(seed=seed + e)
        while env.agents:
            actions = {a: int(rng.integers(21)) for a in env.agents}
            agent_steps += len(actions)
            steps += 1
            env.step(actions)
    seconds = CLOCK() - start
    env.close()
    return seconds, steps, agent_steps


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
    parser.add_argument("--episodes", type=int, default=4, help="episodes per round")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--repeat", type=int, default=20,
                        help="native evaluations of the round's job, timed together")
    add_write_flag(parser)
    args = parser.parse_args()
    params = IQLParams()
    reference = TeamEvaluator("battlefield", 500, params)
    native = NativeTeamEvaluator("battlefield", 500, params)
    recorder = Recorder(reference.env)
    reference.env = recorder
    team = trees(0, 12)
    for evaluator in (reference, native):  # warm-ups, not timed
        evaluator(TeamJob(team, np.random.SeedSequence(10_000), 1))
    recorder.episodes.clear()
    us: dict[str, list[float]] = {"pettingzoo": [], "native": [], "gridworld": [], "bare": []}
    game_steps = agent_steps = 0
    kills: list[float] = []
    for r in range(args.rounds):
        jobs = [TeamJob(team, np.random.SeedSequence(r), args.episodes)
                for _ in range(args.repeat + 1)]  # one each: a job's seed spawns its streams
        recorder.episodes.clear()
        start = CLOCK()
        result = reference(jobs[0])
        seconds = CLOCK() - start
        steps = sum(len(s) for _, s in recorder.episodes)
        start = CLOCK()
        for job in jobs[1:]:
            same = native(job)
        native_seconds = (CLOCK() - start) / args.repeat
        assert same == result, "the backends disagree"
        grid_seconds = gridworld(recorder.inner, recorder.episodes)
        bare_seconds, bare_steps, _ = bare(args.episodes, 100 * r)
        us["pettingzoo"].append(seconds / steps * 1e6)
        us["native"].append(native_seconds / steps * 1e6)
        us["gridworld"].append(grid_seconds / steps * 1e6)
        us["bare"].append(bare_seconds / bare_steps * 1e6)
        game_steps, agent_steps = game_steps + steps, agent_steps + result.agent_steps
        kills.append(result.kills_mean)
        print({k: round(v[-1], 2) for k, v in us.items()}, flush=True)
    reference.close()
    native.close()
    obs = np.random.default_rng(0).random((12, 13, 13, 9)).astype(np.float32)
    counts = np.full(12, 12)
    start = CLOCK()
    for _ in range(500):
        battlefield_features(obs, counts, counts)
    features_us = (CLOCK() - start) / 500 * 1e6
    median = {k: statistics.median(v) for k, v in us.items()}
    per_episode = game_steps / (args.rounds * args.episodes)
    full_episodes = 41 * 60 * 400
    rounds_16 = 41 * math.ceil(60 / 16) * 400

    def hours(backend: str, episodes: int) -> float:
        return round(float(episodes * per_episode * median[backend]) * 1e-6 / 3600, 2)

    data: dict[str, Any] = {
        "episodes_per_round": args.episodes, "rounds": args.rounds,
        "native_repeats": args.repeat, "clock": "cpu", "omp_num_threads": 1,
        "trees": list(team), "game_steps_per_episode_mean": round(per_episode, 1),
        "agent_steps_per_game_step": round(agent_steps / game_steps, 2),
        "training_kills_mean": round(statistics.fmean(kills), 3),
        "us_per_game_step": {k: round(v, 2) for k, v in median.items()},
        "us_per_game_step_rounds": {k: [round(x, 2) for x in v] for k, v in us.items()},
        "native_speedup": round(median["pettingzoo"] / median["native"], 1),
        "vs_gridworld": round(median["gridworld"] / median["native"], 1),
        "pettingzoo_over_bare": round(median["pettingzoo"] / median["bare"], 3),
        "features_us_per_step_12_agents": round(features_us, 1),
        "full_run_episodes": full_episodes,
        "full_run_hours_1_core": {b: hours(b, full_episodes) for b in ("pettingzoo", "native")},
        "full_run_hours_16_cores": {b: hours(b, rounds_16) for b in ("pettingzoo", "native")},
    }
    save("marl_speed.json", data, args.write)
    print({k: v for k, v in data.items() if k not in ("trees", "us_per_game_step_rounds")})
    print(f"native_speedup={data['native_speedup']} vs_gridworld={data['vs_gridworld']}")


if __name__ == "__main__":
    main()
