"""Where the quick vision runs' evaluations go, and how much of their emulation repeats.

    python benchmarks/vision_prefix.py

For each of examples/quick/{pong,bowling,boxing}.toml (``--games``; ``--seed``, default
0): the run's own generations, driven in this process with the same searches, seeds and
jobs as ``dtcc evolve`` on one worker (its best pair and evaluation count are printed, to
compare with the run's log), with a worker that also records, for every evaluation, the
action of each frame, the rewards, the kernels' coordinates, the leaves reached and a few
object positions read from the console's RAM (the ball, the player; used for diagnosis
only, never by the pipeline).

**Prefix sharing.** NoFrameskip-v4 emulation is deterministic (the reset state does not
depend on the seed, which this script checks), so an evaluation whose first k actions equal
an earlier evaluation's passes through the same k emulator states: a cache of cloned states
could skip them. For each evaluation, its longest common action prefix with any earlier
evaluation of the run; reported: the share of evaluations whose prefix is at least 10, 100
and 1 000 frames, and the share of all emulated frames that prefixes could save (an upper
bound: it assumes a saved state at every frame; ``saved_at_every_100`` assumes one every
100 frames).

**Diagnosis.** Per game: how many evaluations end at the step cap, when the first reward
comes, how many evaluations play one action throughout or have a kernel whose best match
never moves, how many have a kernel that follows the ball or the player (|Pearson r| of a
kernel coordinate with the object's RAM coordinate >= 0.8 over the frames where the object
is on screen), the CMA-ES step size per generation (and the mean's length over
sigma * sqrt(n): the stage's argmax does not change when a kernel is scaled, so only the
direction of a sample matters, and a sample of a mean much shorter than that spread is a
nearly random direction) and how many scores tie. Last, a hand-made Pong pair that follows
the ball (``follow_the_ball``), for what the representation can express. Writes
``vision_prefix.json`` (``--write``: the tracked copy).
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from results_io import ROOT, add_write_flag, save

from dtcc.ir.nodes import Action, Compare, Leaf, Split, Var
from dtcc.ir.text import to_text
from dtcc.ir.walk import expr_vars, splits
from dtcc.kinds.vision.config import VisionConfig, load_vision_config
from dtcc.kinds.vision.evaluate import PairJob, PairResult, PairWorker, PipelineAct, stage_of
from dtcc.kinds.vision.run import build
from dtcc.kinds.vision.stage import KERNEL, SCALE
from dtcc.run.executor import SerialExecutor
from dtcc.tasks.atari import Frame, reset_episode

# Object positions in RAM (x address, y address), from the Atari RAM annotations of
# Anand et al. 2019 (AtariARI), checked here by moving the player.
OBJECTS: dict[str, dict[str, tuple[int, int]]] = {
    "PongNoFrameskip-v4": {"ball": (49, 54), "player": (46, 51)},
    "BowlingNoFrameskip-v4": {"ball": (30, 41), "player": (29, 40)},
    "BoxingNoFrameskip-v4": {"player": (32, 34), "enemy": (33, 35)},
}
PREFIXES = (10, 100, 1000)
TRACKS = 0.8


@dataclass
class Episode:
    """What one evaluation did, frame by frame."""

    actions: list[int] = field(default_factory=list)
    coords: list[tuple[int, ...]] = field(default_factory=list)
    leaves: set[int] = field(default_factory=set)
    ram: list[list[int]] = field(default_factory=list)
    rewards: list[tuple[int, float]] = field(default_factory=list)


class RecordingAct(PipelineAct):
    """The pipeline's own decision, plus a record of what it saw and did."""

    def __init__(self, job: PairJob, ale: Any, addresses: list[int]) -> None:
        super().__init__(stage_of(job.kernels), job.tree)
        self.ale, self.addresses, self.episode = ale, addresses, Episode()

    def __call__(self, frame: Frame) -> int:
        if self.scanner is None:
            self.reset(frame)
        coords = self.scanner.coordinates(frame)
        leaf = self.fn(coords)
        action = self.actions[leaf]
        ram = self.ale.getRAM()
        e = self.episode
        e.actions.append(action)
        e.coords.append(tuple(coords))
        e.leaves.add(leaf)
        e.ram.append([int(ram[a]) for a in self.addresses])
        return action


class RecordingWorker(PairWorker):
    """The run's worker; it keeps every evaluation's record (one per episode)."""

    def __init__(self, env_id: str) -> None:
        super().__init__(env_id, share_prefixes=False)
        self.addresses = [a for xy in OBJECTS[env_id].values() for a in xy]
        self.records: list[dict[str, Any]] = []
        self.generation = 0
        self.resets: set[bytes] = set()

    def __call__(self, job: PairJob) -> PairResult:
        returns, steps = [], 0
        for seed in job.seeds:
            act = RecordingAct(job, self.env.unwrapped.ale, self.addresses)
            total, n = self._play(act, seed, job.max_steps)
            returns.append(total)
            steps += n
            self.records.append(self._record(job, act.episode, total, n))
        return PairResult(statistics.fmean(returns), tuple(returns), steps)

    def _play(self, act: RecordingAct, seed: int, cap: int | None) -> tuple[float, int]:
        """``dtcc.tasks.atari.run_episode``, step for step, keeping the rewards."""
        frame = reset_episode(self.env, seed)
        self.resets.add(frame.tobytes() + self.env.unwrapped.ale.getRAM().tobytes())
        total, steps = 0.0, 0
        while cap is None or steps < cap:
            frame, reward, terminated, truncated, _ = self.env.step(act(frame))
            if reward:
                act.episode.rewards.append((steps, float(reward)))
            total += float(reward)
            steps += 1
            if terminated or truncated:
                break
        return total, steps

    def _record(self, job: PairJob, e: Episode, total: float, n: int) -> dict[str, Any]:
        read = sorted({v for s in splits(job.tree) for v in
                       (*expr_vars(s.test.left), *expr_vars(s.test.right))})
        return {"generation": self.generation, "actions": np.asarray(e.actions, np.uint8),
                "coords": np.asarray(e.coords, np.int64), "ram": np.asarray(e.ram, np.int64),
                "leaves": len(e.leaves), "reads": read, "return": total, "steps": n,
                "capped": job.max_steps is not None and n >= job.max_steps,
                "rewards": e.rewards}


def drive(config: VisionConfig) -> tuple[RecordingWorker, list[dict[str, Any]], Any]:
    """The run's generations with the recording worker; per generation its log figures."""
    gens = build(config, None)
    executor = SerialExecutor(RecordingWorker, (config.task.env,))
    worker = executor._worker
    assert isinstance(worker, RecordingWorker)
    rows = []
    for g in range(config.run.generations + 1):
        worker.generation = g
        row = gens.step(executor, lambda n: None)
        es = gens.cma.es
        spread = float(es.sigma) * np.sqrt(len(es.mean))
        row.update(sigma=float(es.sigma), mean_over_spread=float(np.linalg.norm(es.mean))
                   / spread, vision_scores=gens.cma.told[-1],
                   tree_scores=list(gens.gp.scores or []))
        rows.append(row)
    executor.shutdown()
    return worker, rows, gens.best


def common_prefixes(records: list[dict[str, Any]], same_generation: bool) -> list[int]:
    """Each evaluation's longest common action prefix with an earlier one."""
    found = []
    for i, rec in enumerate(records):
        a, best = rec["actions"], 0
        for other in records[:i]:
            if same_generation and other["generation"] != rec["generation"]:
                continue
            b = other["actions"]
            m = min(len(a), len(b))
            diff = np.flatnonzero(a[:m] != b[:m])
            best = max(best, int(diff[0]) if diff.size else m)
        found.append(best)
    return found


def prefix_figures(records: list[dict[str, Any]]) -> dict[str, Any]:
    """The prefix-sharing figures of one run (see the module docstring)."""
    frames = sum(r["steps"] for r in records)
    out: dict[str, Any] = {"evaluations": len(records), "frames": frames}
    for name, same in (("any_earlier", False), ("same_generation", True)):
        lcp = np.asarray(common_prefixes(records, same))
        out[name] = {
            **{f"share_ge_{k}": round(float(np.mean(lcp >= k)), 4) for k in PREFIXES},
            "frames_saved_share": round(float(lcp.sum()) / frames, 4),
            "saved_at_every_100": round(float((lcp // 100 * 100).sum()) / frames, 4),
            "identical_episodes": int(sum(
                int(v) == r["steps"] for v, r in zip(lcp, records, strict=True))),
            "median": float(np.median(lcp)), "max": int(lcp.max())}
    return out


def tracked(rec: dict[str, Any], objects: dict[str, tuple[int, int]]) -> dict[str, list[int]]:
    """Object name -> the kernels whose x or y follows it (|r| >= TRACKS, on screen)."""
    coords, ram, found = rec["coords"], rec["ram"], {}
    for o, name in enumerate(objects):
        ox, oy = ram[:, 2 * o], ram[:, 2 * o + 1]
        seen = (ox != 0) & (oy != 0)
        kernels = []
        for k in range(coords.shape[1] // 2):
            for axis, obj in ((0, ox), (1, oy)):
                c, v = coords[seen, 2 * k + axis], obj[seen]
                if len(c) > 2 and c.std() > 0 and v.std() > 0 and \
                        abs(float(np.corrcoef(c, v)[0, 1])) >= TRACKS:
                    kernels.append(k)
                    break
        found[name] = kernels
    return found


def frozen_kernels(rec: dict[str, Any]) -> list[int]:
    """Kernels whose best match never moved in the episode."""
    coords = rec["coords"]
    return [k for k in range(coords.shape[1] // 2)
            if len(np.unique(coords[:, 2 * k:2 * k + 2], axis=0)) == 1]


def share(flags: list[bool]) -> float:
    """The share of True among ``flags``."""
    return round(float(np.mean(flags)), 4) if flags else 0.0


def diagnosis(records: list[dict[str, Any]], rows: list[dict[str, Any]],
              objects: dict[str, tuple[int, int]]) -> dict[str, Any]:
    """Where the evaluations went (see the module docstring)."""
    firsts = [r["rewards"][0][0] for r in records if r["rewards"]]
    frozen = [frozen_kernels(r) for r in records]
    follows = [tracked(r, objects) for r in records]
    reads_live = [any(v // 2 not in f for v in r["reads"]) for r, f in
                  zip(records, frozen, strict=True)]
    out: dict[str, Any] = {
        "capped_share": share([r["capped"] for r in records]),
        "steps_median": float(np.median([r["steps"] for r in records])),
        "no_reward_share": share([not r["rewards"] for r in records]),
        "first_reward_step_median": float(np.median(firsts)) if firsts else None,
        "positive_reward_share": share([any(v > 0 for _, v in r["rewards"])
                                        for r in records]),
        "returns": dict(sorted(Counter(r["return"] for r in records).items())),
        "one_action_share": share([len(np.unique(r["actions"])) == 1 for r in records]),
        "one_leaf_share": share([r["leaves"] == 1 for r in records]),
        "a_frozen_kernel_share": share([bool(f) for f in frozen]),
        "all_kernels_frozen_share": share([len(f) == r["coords"].shape[1] // 2
                                           for f, r in zip(frozen, records, strict=True)]),
        "tree_reads_no_moving_kernel_share": share([not v for v in reads_live])}
    for name in objects:
        out[f"follows_{name}_share"] = share([bool(f[name]) for f in follows])
        out[f"tree_reads_{name}_follower_share"] = share([
            any(v // 2 in f[name] for v in r["reads"])
            for r, f in zip(records, follows, strict=True)])
    out["generations"] = [{
        "generation": g, "best": row["best"], "evaluations": row["evaluations"],
        "sigma": round(row["sigma"], 5), "mean_over_spread": round(row["mean_over_spread"], 3),
        "distinct_vision_scores": len(set(row["vision_scores"])),
        "distinct_tree_scores": len(set(row["tree_scores"]))} for g, row in enumerate(rows)]
    return out


def run(game: str, seed: int) -> dict[str, Any]:
    """One quick config's recorded run and its figures."""
    path = ROOT / "examples" / "quick" / f"{game}.toml"
    config = load_vision_config(path, {"seed": seed})
    worker, rows, best = drive(config)
    objects = OBJECTS[config.task.env]
    best_record = max(worker.records, key=lambda r: r["return"])
    return {"config": str(path.relative_to(ROOT)), "seed": seed,
            "train_cap": config.train_cap, "one_reset_state": len(worker.resets) == 1,
            "best_pair": {"score": best.score, "generation": best.generation,
                          "tree": to_text(best.tree),
                          "follows": tracked(best_record, objects),
                          "frozen_kernels": frozen_kernels(best_record)},
            "prefix": prefix_figures(worker.records),
            "diagnosis": diagnosis(worker.records, rows, objects)}


def follow_the_ball() -> dict[str, Any]:
    """Pong: a hand-made pair that follows the ball, to see what the representation can say.

    Kernel 0 is green minus red and blue (the player's paddle is the only green object),
    kernel 1 a white centre minus its surround (the ball; the walls and the background are
    uniform, so they cancel); the tree is one split, ``kernel1_y < kernel0_y``: up (RIGHT)
    when the ball is above the paddle's best match, else down (LEFT).
    """
    green = np.zeros((KERNEL, KERNEL, 3))
    green[:, :, :] = (-1.0, 1.0, -1.0)
    ball = np.full((KERNEL, KERNEL, 3), -1.0 / 24)
    ball[2, 2, :] = 1.0
    kernels = np.rint(np.stack([green, ball]) * SCALE).astype(np.int64)
    tree = Split(Compare("<", Var(3), Var(1)), Leaf(0, Action(2)), Leaf(1, Action(3)))
    worker = PairWorker("PongNoFrameskip-v4", share_prefixes=False)
    out: dict[str, Any] = {"tree": to_text(tree)}
    for name, cap in (("in_1000_frames", 1000), ("whole_game", None)):
        r = worker(PairJob(tuple(kernels.reshape(-1).tolist()), tree, (0,), cap))
        out[name] = {"return": r.score, "frames": r.steps}
    worker.close()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", default="pong,bowling,boxing")
    parser.add_argument("--seed", type=int, default=0)
    add_write_flag(parser)
    args = parser.parse_args()
    results = {}
    for game in args.games.split(","):
        results[game] = run(game, args.seed)
        print(json.dumps({game: results[game]}))
    hand = follow_the_ball()
    print(json.dumps({"pong_follow_the_ball": hand}))
    save("vision_prefix.json", {"games": results, "pong_follow_the_ball": hand}, args.write)


if __name__ == "__main__":
    main()
