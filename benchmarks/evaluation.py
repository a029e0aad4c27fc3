"""µs per environment step of fitness evaluation: bare env, dtcc, thesis-style; native, C.

(a) bare: gymnasium stepping alone. It replays, from a pre-drawn array, the very actions
    (b) took, episode by episode with the same reset seeds, so (a) and (b) do identical
    environment work (same trajectories, same resets); (b) − (a) is dtcc's own cost.
(b) dtcc: ``Evaluator.train`` — compiled closure, Q-learning leaves, learning on (the
    closure cache is cleared each repeat, so compilation is included).
(c) thesis-style: the loop of the original code — the tree as Python source exec'd per step
    into ``out``/``leaf`` variables, numpy arrays for leaf Q-values, ``np.random`` for
    ε-greedy and numpy argmax, and a Q update per step. It does all of that work, but the
    action it sends to the environment is the one (b) took at that step (and its update
    uses that action), so (c) steps through the very trajectories of (a) and (b): the same
    number of steps per episode, asserted.
All three use ``gymnasium.make(id, disable_env_checker=True)`` (TimeLimit kept), the same
Q-learning parameters and the same episode seeds. Two trees: ``early`` (the structure of an
evolved tree whose untrained leaves fail in ~20 steps) and ``late`` (the solved 2-split tree
of ``tests/data/quick_cartpole.policy.json`` with learned leaves, seeded so that 9
episodes in 10 last the full 500 steps). Measurements are interleaved per repeat and the medians
reported, in process CPU time by default (other jobs on a shared machine inflate wall time
unevenly; ``--clock wall`` for perf_counter). Last lines, one per tree:
``<tree>: overhead=<b/a> speedup_vs_thesis=<c/b>``.

Then the backends, on CartPole-v1 and MountainCar-v0 at an early and a late tree: (b) the
gymnasium backend, (d) the native backend (``NativeEvaluator.train``: numba kernels) and
(e) a plain C loop (``benchmarks/c_reference.py``, gcc -O2: the same seeding, dynamics,
tree and Q-learning). All three must return the same returns and Q-values (asserted), so
they walk identical trajectories. Last line, over the four (task, tree) cases, the worst of
each ratio: ``native_speedup=<min gym/native> vs_c=<max native/c>``. Results:
``evaluation.json`` under ``runs/benchmarks/results/`` (the tracked ``benchmarks/results/``
with ``--write``).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import Any

import gymnasium
import numpy as np
from c_reference import CReference
from results_io import add_write_flag, save

from dtcc.ir.nodes import Compare, Const, Leaf, Learned, Split, Tree, Var
from dtcc.ir.walk import leaves, number_leaves
from dtcc.rl import Evaluator, QParams, clear_cache, episode_seeds
from dtcc.rl.episodes import BRANCHES
from dtcc.rl.native.evaluator import NativeEvaluator, warm_up
from dtcc.rl.native.rng import branch_entropy
from dtcc.rl.native.tasks import ENV_CODES
from dtcc.tasks import TaskSpec, get_task

CLOCK = time.process_time  # CPU time of this process: robust when other jobs share the cores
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


def solved_tree() -> Tree:
    """The simplified quick CartPole tree (θ < −0.018, then ω < −0.346), leaves learned."""
    return number_leaves(_if(2, "<", -0.018, _leaf(), _if(3, "<", -0.346, _leaf(), _leaf())))


def thesis_source(tree: Tree) -> str:
    """The tree as the original code's phenotype becomes after its leaf substitution."""
    lines: list[str] = []

    def emit(node: Tree, indent: str) -> None:
        if isinstance(node, Leaf):
            lines.append(f'{indent}out = "leaf_{node.id}.get_action()"; leaf = "leaf_{node.id}"')
            return
        assert isinstance(node, Split)
        test = node.test
        assert isinstance(test.left, Var) and isinstance(test.right, Const)
        lines.append(f"{indent}if _in_{test.left.index} {test.op} {test.right.value!r}:")
        emit(node.then, indent + "    ")
        lines.append(f"{indent}else:")
        emit(node.other, indent + "    ")

    emit(tree, "")
    return "\n".join(lines) + "\n"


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
    """The original code's tree object: the phenotype exec'd per step with its leaves.

    ``replay`` (optional) is the action to send at each step: the leaf still draws its own
    ε-greedy action (the work is done), then the replayed one is taken and learned from.
    """

    def __init__(self, source: str, n_leaves: int) -> None:
        self.code = compile(source, "<string>", "exec", optimize=2)
        self.leaves = {f"leaf_{i}": ThesisLeaf(2) for i in range(n_leaves)}
        self.last_leaf: ThesisLeaf | None = None
        self.reward = 0.0

    def __call__(self, obs: list[float], replay: int | None = None) -> int:
        variables: dict[str, Any] = {f"_in_{i}": v for i, v in enumerate(obs)}
        variables.update(self.leaves)
        exec(self.code, variables)
        leaf = self.leaves[variables["leaf"]]
        if self.last_leaf is not None:
            self.last_leaf.update(self.reward, float(np.max(leaf.q)))
        self.last_leaf = leaf
        action = leaf.get_action()
        if replay is not None:
            leaf.last_action = action = replay
        return action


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


def thesis_loop(env: Any, tree: Tree, seeds: list[int], seed: int,
                actions: list[list[int]]) -> tuple[float, int]:
    """The original fitness loop on (b)'s trajectories: exec'd tree, numpy leaves, updates."""
    np.random.seed(seed)
    thesis, steps = ThesisTree(thesis_source(tree), len(leaves(tree))), 0
    start = CLOCK()
    for env_seed, episode in zip(seeds, actions, strict=True):
        obs, _ = env.reset(seed=env_seed)
        thesis.last_leaf = None
        for replay in episode:
            obs, reward, terminated, truncated, _ = env.step(thesis(list(obs.flatten()), replay))
            thesis.reward = reward
            steps += 1
            if terminated or truncated:
                break
        thesis(list(obs.flatten()))  # the original's last update, from the final state
    return CLOCK() - start, steps


def late_seed(task: TaskSpec, tree: Tree, episodes: int) -> int:
    """The first seed whose training episodes of ``tree`` last 500 steps 9 times in 10.

    (ε-greedy exploration ends an episode early now and then.)
    """
    for seed in range(200):
        lengths = [len(e) for e in record_actions(task, tree, seed, episodes)]
        if sum(n == 500 for n in lengths) >= 0.9 * episodes:
            return seed
    raise SystemExit("no seed in 0..199 keeps the late tree up for 500 steps 9 times in 10")


def measure(task: TaskSpec, tree: Tree, seed: int, episodes: int,
            repeats: int) -> dict[str, Any]:
    """Interleaved repeats of (a), (b), (c) on one tree and seed; all on one trajectory set."""
    env = gymnasium.make(task.id, disable_env_checker=True)  # what TaskSpec.make builds
    evaluator = Evaluator(task, PARAMS, n_episodes=episodes)
    seeds = episode_seeds(seed, episodes, "train")
    actions = record_actions(task, tree, seed, episodes)
    samples: dict[str, list[float]] = {"bare": [], "dtcc": [], "thesis": []}
    steps: dict[str, int] = {}
    runs: tuple[tuple[str, Callable[[], tuple[float, int]]], ...] = (
        ("bare", lambda: bare(env, seeds, actions)),
        ("dtcc", lambda: dtcc_loop(evaluator, tree, seed)),
        ("thesis", lambda: thesis_loop(env, tree, seeds, seed, actions)),
    )
    for _ in range(repeats):  # interleaved, so load changes hit all three alike
        for name, run in runs:
            seconds, n = run()
            samples[name].append(seconds / n * 1e6)
            steps[name] = n
    assert steps["bare"] == steps["dtcc"] == steps["thesis"] == sum(map(len, actions)), steps
    us = {name: statistics.median(values) for name, values in samples.items()}
    return {"seed": seed, "steps_per_repeat": steps,
            "steps_per_episode": steps["dtcc"] / episodes, "us_per_step_median": us,
            "overhead": us["dtcc"] / us["bare"], "speedup_vs_thesis": us["thesis"] / us["dtcc"],
            "us_per_step_samples": samples}


def mountaincar_trees() -> dict[str, Tree]:
    """``early``: a tree that never reaches the flag (200-step episodes); ``late``: the
    velocity-sign split that solves the task once its two leaves learn to push with v."""
    early = _if(1, "<", 0.0, _if(0, ">", -0.9, _leaf(), _leaf()), _leaf())
    return {"early": number_leaves(early),
            "late": number_leaves(_if(1, "<", 0.0, _leaf(), _leaf()))}


def _same_run(native: Any, cref: CReference, gym: Any, task: TaskSpec, tree: Tree,
              seed: int, episodes: int) -> int:
    """Assert the three loops agree on returns and Q-values; the steps of one run."""
    want = gym.train(tree, seed)
    got = native.train(tree, seed)
    steps, returns, q = _c_train(cref, task, seed, episodes)
    assert got == want, "native and gymnasium backends differ"
    assert returns.tolist() == list(want.returns) and q.tolist() == [list(r) for r in want.q]
    assert steps == want.steps
    return steps


def _c_train(cref: CReference, task: TaskSpec, seed: int, episodes: int) -> Any:
    return cref.train(ENV_CODES[task.id], episodes, int(task.max_episode_steps or 0),
                      branch_entropy(seed, BRANCHES["train"]),
                      branch_entropy(seed, BRANCHES["q"]), task.n_actions, PARAMS.epsilon,
                      float(PARAMS.learning_rate), PARAMS.discount)


def backends(task: TaskSpec, tree: Tree, seed: int, episodes: int,
             repeats: int) -> dict[str, Any]:
    """Interleaved repeats of the gymnasium backend, the native backend and the C loop."""
    gym = Evaluator(task, PARAMS, n_episodes=episodes)
    native = NativeEvaluator(task, PARAMS, n_episodes=episodes)
    cref = CReference(tree, len(leaves(tree)), 12 * 2 * 3.141592653589793 / 360)
    steps = _same_run(native, cref, gym, task, tree, seed, episodes)

    def timed(run: Callable[[], Any]) -> float:
        start = CLOCK()
        run()
        return (CLOCK() - start) / steps * 1e6

    runs: dict[str, Callable[[], Any]] = {
        "gymnasium": lambda: gym.train(tree, seed),
        "native": lambda: native.train(tree, seed),
        "c": lambda: _c_train(cref, task, seed, episodes)}
    samples: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, run in runs.items():
            samples[name].append(timed(run))
    us = {name: statistics.median(values) for name, values in samples.items()}
    return {"seed": seed, "steps_per_repeat": steps, "steps_per_episode": steps / episodes,
            "us_per_step_median": us, "native_speedup": us["gymnasium"] / us["native"],
            "vs_c": us["native"] / us["c"], "us_per_step_samples": samples}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=50, help="episodes per repeat")
    parser.add_argument("--repeats", type=int, default=21, help="repeats (medians reported)")
    parser.add_argument("--seed", type=int, default=0, help="the early tree's seed")
    parser.add_argument("--clock", choices=("cpu", "wall"), default="cpu",
                        help="cpu: process CPU time (default; robust on shared machines); "
                             "wall: perf_counter")
    add_write_flag(parser)
    args = parser.parse_args()
    global CLOCK
    CLOCK = time.process_time if args.clock == "cpu" else time.perf_counter
    task = get_task("CartPole-v1")
    trees = {"early": (evolved_tree(), args.seed),
             "late": (solved_tree(), late_seed(task, solved_tree(), args.episodes))}
    report: dict[str, Any] = {
        "benchmark": "evaluation", "env": "CartPole-v1", "episodes": args.episodes,
        "repeats": args.repeats, "clock": args.clock, "gymnasium": gymnasium.__version__}
    for name, (tree, seed) in trees.items():
        report[name] = measure(task, tree, seed, args.episodes, args.repeats)
    report["native_warm_up_seconds"] = warm_up()
    cases = {("CartPole-v1", name): pair for name, pair in trees.items()}
    cases.update({("MountainCar-v0", name): (tree, args.seed)
                  for name, tree in mountaincar_trees().items()})
    report["backends"] = {f"{env} {name}": backends(get_task(env), tree, seed, args.episodes,
                                                    args.repeats)
                          for (env, name), (tree, seed) in cases.items()}
    save("evaluation.json", report, args.write)
    for name in trees:
        part = report[name]
        for loop in ("bare", "dtcc", "thesis"):
            print(f"{name:>5} {loop:>7}: {part['us_per_step_median'][loop]:7.2f} µs/step "
                  f"({part['steps_per_repeat'][loop]} steps/repeat)")
    for name in trees:
        print(f"{name}: overhead={report[name]['overhead']:.2f} "
              f"speedup_vs_thesis={report[name]['speedup_vs_thesis']:.2f} "
              f"({report[name]['steps_per_episode']:.0f} steps/episode)")
    for case, part in report["backends"].items():
        us = part["us_per_step_median"]
        print(f"{case:>20}: gymnasium {us['gymnasium']:7.3f}  native {us['native']:7.4f}  "
              f"C {us['c']:7.4f} µs/step ({part['steps_per_episode']:.0f} steps/episode): "
              f"native_speedup={part['native_speedup']:.0f} vs_c={part['vs_c']:.2f}")
    parts = report["backends"].values()
    print(f"native_speedup={min(p['native_speedup'] for p in parts):.0f} "
          f"vs_c={max(p['vs_c'] for p in parts):.2f}")


if __name__ == "__main__":
    main()
