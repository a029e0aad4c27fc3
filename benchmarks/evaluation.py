"""µs per environment step of fitness evaluation on CartPole-v1: bare env, dtcc, thesis-style.

(a) bare: gymnasium stepping alone. It replays, from a pre-drawn array, the very actions
    (b) took, episode by episode with the same reset seeds, so (a) and (b) do identical
    environment work (same trajectories, same resets); (b) − (a) is dtcc's own cost.
(b) dtcc: ``Evaluator.train`` — compiled closure, Q-learning leaves, learning on (the
    closure cache is cleared each repeat, so compilation is included).
(c) thesis-style: the loop of the original code — the tree as Python source exec'd per step
    into ``out``/``leaf`` variables, numpy arrays for leaf Q-values, ``np.random`` for
    ε-greedy and numpy argmax.
All three use ``gymnasium.make(id, disable_env_checker=True)`` (TimeLimit kept), the same
tree, the same Q-learning parameters and the same episode seeds; measurements are
interleaved per repeat and the medians reported, in process CPU time by default (other jobs
on a shared machine inflate wall time unevenly; ``--clock wall`` for perf_counter). Last line:
``overhead=<b/a> speedup_vs_thesis=<c/b>``.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

from dtcc.ir.nodes import Compare, Const, Leaf, Learned, Split, Tree, Var
from dtcc.ir.walk import number_leaves
from dtcc.rl import Evaluator, QParams, clear_cache, episode_seeds
from dtcc.tasks import TaskSpec, get_task

CLOCK = time.process_time  # CPU time of this process: robust when other jobs share the cores
RESULTS = Path(__file__).parent / "results" / "evaluation.json"
PARAMS = QParams(epsilon=0.05, learning_rate=0.001, discount=0.9, q_low=-1.0, q_high=1.0)


def _leaf() -> Leaf:
    return Leaf(0, Learned())


def _if(var: int, op: str, value: float, then: Tree, other: Tree) -> Split:
    return Split(Compare(op, Var(var), Const(value)), then, other)  # type: ignore[arg-type]


def evolved_tree() -> Tree:
    """The structure of a best orthogonal CartPole tree of the thesis' runs (5 splits).

    Splits on ω (x[3]) and θ (x[2]) with Table 3.1 constants; its leaves learn here.
    """
    inner = _if(2, ">", -0.008, _if(3, ">", -0.226, _leaf(), _leaf()), _leaf())
    middle = _if(3, "<", -0.626, _leaf(), _if(2, "<", 0.152, inner, _leaf()))
    return number_leaves(_if(3, "<", 0.414, middle, _leaf()))


THESIS_SOURCE = """\
if _in_3 < 0.414:
    if _in_3 < -0.626:
        out = "leaf_0.get_action()"; leaf = "leaf_0"
    else:
        if _in_2 < 0.152:
            if _in_2 > -0.008:
                if _in_3 > -0.226:
                    out = "leaf_1.get_action()"; leaf = "leaf_1"
                else:
                    out = "leaf_2.get_action()"; leaf = "leaf_2"
            else:
                out = "leaf_3.get_action()"; leaf = "leaf_3"
        else:
            out = "leaf_4.get_action()"; leaf = "leaf_4"
else:
    out = "leaf_5.get_action()"; leaf = "leaf_5"
"""
"""The tree as the original code's phenotype becomes after its leaf substitution."""


class RecordActions(gymnasium.Wrapper):
    """Records the actions of each episode, so (a) can replay exactly what (b) did."""

    def __init__(self, env: Any) -> None:
        super().__init__(env)
        self.episodes: list[list[int]] = []

    def reset(self, **kwargs: Any) -> Any:
        self.episodes.append([])
        return self.env.reset(**kwargs)

    def step(self, action: int) -> Any:
        self.episodes[-1].append(action)
        return self.env.step(action)


def record_actions(task: TaskSpec, tree: Tree, seed: int, episodes: int) -> list[list[int]]:
    """The actions ``Evaluator.train`` takes per episode (an untimed run, same seed)."""
    with Evaluator(task, PARAMS, n_episodes=episodes) as evaluator:
        recorder = RecordActions(evaluator.env)
        evaluator.env = recorder
        evaluator.train(tree, seed)
    return recorder.episodes


class ThesisLeaf:
    """An ε-greedy Q-learning leaf as in the original code: numpy values, np.random."""

    def __init__(self, n_actions: int) -> None:
        self.q = np.random.uniform(PARAMS.q_low, PARAMS.q_high, n_actions)
        self.iteration = [1] * n_actions
        self.last_action = 0

    def get_action(self) -> int:
        if np.random.uniform() < PARAMS.epsilon:
            action = np.random.randint(len(self.q))
        else:
            best, top = [0], -float("inf")
            for i, v in enumerate(self.q):  # the original breaks ties at random
                if v > top:
                    top, best = v, [i]
                elif v == top:
                    best.append(i)
            action = np.random.choice(best)
        self.last_action = action
        self.iteration[action] += 1
        return int(action)

    def update(self, reward: float, qprime: float) -> None:
        a = self.last_action
        self.q[a] += 0.001 * (reward + PARAMS.discount * qprime - self.q[a])


class ThesisTree:
    """The original code's tree object: the phenotype exec'd per step with its leaves."""

    def __init__(self) -> None:
        self.code = compile(THESIS_SOURCE, "<string>", "exec", optimize=2)
        self.leaves = {f"leaf_{i}": ThesisLeaf(2) for i in range(6)}
        self.last_leaf: ThesisLeaf | None = None
        self.reward = 0.0

    def __call__(self, obs: list[float]) -> int:
        variables: dict[str, Any] = {f"_in_{i}": v for i, v in enumerate(obs)}
        variables.update(self.leaves)
        exec(self.code, variables)
        leaf = self.leaves[variables["leaf"]]
        if self.last_leaf is not None:
            self.last_leaf.update(self.reward, float(np.max(leaf.q)))
        self.last_leaf = leaf
        return leaf.get_action()


def bare(env: Any, seeds: list[int], actions: list[list[int]]) -> tuple[float, int]:
    reset, step = env.reset, env.step
    start = CLOCK()
    for env_seed, episode in zip(seeds, actions, strict=True):
        reset(seed=env_seed)
        for action in episode:
            step(action)
    return CLOCK() - start, sum(map(len, actions))


def dtcc_loop(evaluator: Evaluator, tree: Tree, seed: int) -> tuple[float, int]:
    clear_cache()
    start = CLOCK()
    result = evaluator.train(tree, seed)
    return CLOCK() - start, result.steps


def thesis_loop(env: Any, seeds: list[int], seed: int) -> tuple[float, int]:
    """The original fitness loop: exec'd tree, numpy leaves, a final bootstrap update."""
    np.random.seed(seed)
    tree, steps = ThesisTree(), 0
    start = CLOCK()
    for env_seed in seeds:
        obs, _ = env.reset(seed=env_seed)
        tree.last_leaf = None
        while True:
            action = tree(list(obs.flatten()))
            obs, reward, terminated, truncated, _ = env.step(action)
            tree.reward = reward
            steps += 1
            if terminated or truncated:
                break
        tree(list(obs.flatten()))  # the original's last update, from the final state
    return CLOCK() - start, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=50, help="episodes per repeat")
    parser.add_argument("--repeats", type=int, default=21, help="repeats (medians reported)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--clock", choices=("cpu", "wall"), default="cpu",
                        help="cpu: process CPU time (default; robust on shared machines); "
                             "wall: perf_counter")
    args = parser.parse_args()
    global CLOCK
    CLOCK = time.process_time if args.clock == "cpu" else time.perf_counter
    task, tree = get_task("CartPole-v1"), evolved_tree()
    env = gymnasium.make(task.id, disable_env_checker=True)  # what TaskSpec.make builds
    evaluator = Evaluator(task, PARAMS, n_episodes=args.episodes)
    seeds = episode_seeds(args.seed, args.episodes, "train")
    actions = record_actions(task, tree, args.seed, args.episodes)
    samples: dict[str, list[float]] = {"bare": [], "dtcc": [], "thesis": []}
    steps: dict[str, int] = {}
    runs: tuple[tuple[str, Callable[[], tuple[float, int]]], ...] = (
        ("bare", lambda: bare(env, seeds, actions)),
        ("dtcc", lambda: dtcc_loop(evaluator, tree, args.seed)),
        ("thesis", lambda: thesis_loop(env, seeds, args.seed)),
    )
    for _ in range(args.repeats):  # interleaved, so load changes hit all three alike
        for name, run in runs:
            seconds, n = run()
            samples[name].append(seconds / n * 1e6)
            steps[name] = n
    write_report(args, samples, steps)


def write_report(args: argparse.Namespace, samples: dict[str, list[float]],
                 steps: dict[str, int]) -> None:
    us = {name: statistics.median(values) for name, values in samples.items()}
    overhead, speedup = us["dtcc"] / us["bare"], us["thesis"] / us["dtcc"]
    report = {
        "benchmark": "evaluation", "env": "CartPole-v1", "episodes": args.episodes,
        "repeats": args.repeats, "seed": args.seed, "clock": args.clock,
        "steps_per_repeat": steps, "us_per_step_median": us, "us_per_step_samples": samples,
        "overhead": overhead, "speedup_vs_thesis": speedup,
        "python": platform.python_version(), "gymnasium": gymnasium.__version__,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2) + "\n")
    for name in ("bare", "dtcc", "thesis"):
        print(f"{name:>7}: {us[name]:7.2f} µs/step ({steps[name]} steps/repeat)")
    print(f"overhead={overhead:.2f} speedup_vs_thesis={speedup:.2f}")


if __name__ == "__main__":
    main()
