"""Prefix sharing on real ALE: every result equals plain emulation's, and steps are saved."""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.errors import DtccError
from dtcc.ir.nodes import Action, Leaf, Tree
from dtcc.kinds.vision.evaluate import PairJob, PairWorker, pipeline_act, stage_of
from dtcc.kinds.vision.gp import GPParams, random_tree
from dtcc.kinds.vision.prefix import PrefixCache
from dtcc.kinds.vision.stage import VisionStage
from dtcc.tasks.atari import atari_task, make_env, run_episode
from tests.kinds.vision.helpers import colour_kernel, paddle_tree, random_stage, recorded


def _kernels(seed: int) -> tuple[int, ...]:
    return tuple(random_stage(seed).kernels.reshape(-1).tolist())


def _jobs(game: str) -> list[PairJob]:
    """Duplicates, pipelines that part after a shared start, caps that grow, constants."""
    n = atari_task(game).n_actions
    p = GPParams(n_inputs=4, n_actions=n)
    trees: list[Tree] = [random_tree(np.random.default_rng(s), p, full=s % 2 == 0)
                         for s in range(6)]
    jobs = []
    for i, tree in enumerate(trees):
        for kernels in (_kernels(i), _kernels(i + 10)):
            jobs.append(PairJob(kernels, tree, (i,), 250 + 40 * i))
    jobs += [jobs[0], jobs[3], PairJob(jobs[0].kernels, trees[0], (9,), 700)]
    jobs += [PairJob(_kernels(k), Leaf(0, Action(a)), (k,), 300) for k, a in ((1, 0), (2, 0),
                                                                             (3, 1))]
    return jobs


@pytest.mark.parametrize("game", ["PongNoFrameskip-v4", "BoxingNoFrameskip-v4"])
def test_sharing_gives_plain_emulations_results_job_by_job(game: str) -> None:
    plain, shared = PairWorker(game, share_prefixes=False), PairWorker(game)
    assert plain.cache is None and shared.cache is not None
    shared.cache.every = 7  # divergences fall between snapshots: restores replay steps
    for job in _jobs(game):
        assert shared(job) == plain(job)
    cache = shared.cache
    assert 0 < cache.emulated < cache.played and cache.saved() > 0.2
    plain.close()
    shared.close()


def test_a_repeated_evaluation_emulates_nothing_and_a_longer_cap_only_the_rest() -> None:
    game = "PongNoFrameskip-v4"
    worker = PairWorker(game)
    cache = worker.cache
    assert cache is not None
    job = PairJob(_kernels(0), paddle_tree(), (0,), 400)
    first = worker(job)
    assert (cache.played, cache.emulated) == (400, 400)
    assert worker(PairJob(job.kernels, job.tree, (5,), 400)) == first
    assert (cache.played, cache.emulated) == (800, 400)
    longer = worker(PairJob(job.kernels, job.tree, (0,), 600))
    assert cache.emulated == 600  # the end snapshot: no replay
    assert longer == PairWorker(game, share_prefixes=False)(PairJob(job.kernels, job.tree,
                                                                    (0,), 600))


def test_whole_games_end_where_they_ended_and_a_full_cache_starts_again() -> None:
    game = "PongNoFrameskip-v4"
    green = np.stack([colour_kernel((-1.0, 1.0, -1.0))] * 2).reshape(-1)
    job = PairJob(tuple(green.tolist()), Leaf(0, Action(0)), (0,), None)
    plain = PairWorker(game, share_prefixes=False)(job)
    worker = PairWorker(game)
    assert worker.cache is not None
    worker.cache.budget = 1  # over budget after every episode: each one starts a new trie
    assert worker(job) == plain and worker(job) == plain
    assert worker.cache.saved() == 0.0 and plain.score == -21.0
    worker.cache.budget = 2 ** 30
    assert worker(job) == plain and worker(job) == plain
    assert worker.cache.saved() == pytest.approx(0.5)  # the 3rd and 4th replay the 2nd


class Scripted:
    """Plays the given actions and keeps the stage's view of every frame it is shown."""

    scanner = None

    def __init__(self, actions: list[int]) -> None:
        self.stage = STAGE
        self.actions, self.seen = actions, []  # type: list[int], list[bytes]

    def __call__(self, frame: np.ndarray) -> int:
        self.seen.append(STAGE.preprocess(frame).tobytes())
        return self.actions[len(self.seen) - 1]


STAGE = random_stage(0)


def test_branches_of_branches_restore_through_their_ancestors() -> None:
    # A; B follows A for 120 steps; C follows B for 133 (B's first snapshot is at 150, so
    # C's restore takes A's snapshot at 100 and replays A's steps to 120, then B's).
    rng = np.random.default_rng(8)
    a = rng.integers(4, size=300).tolist()
    b = a[:120] + rng.integers(4, size=180).tolist()
    b[120] = (a[120] + 1) % 4
    c = b[:133] + [(b[133] + 2) % 4] + rng.integers(4, size=166).tolist()
    env = make_env("PongNoFrameskip-v4")
    cache = PrefixCache(make_env("PongNoFrameskip-v4"))
    for actions in (a, b, c, c, b):
        plain, shared = Scripted(actions), Scripted(actions)
        assert cache.play(shared, 0, 300) == run_episode(env, plain, 0, 300)
        assert shared.seen == plain.seen
    assert cache.played == 1500 and cache.emulated == 300 + (20 + 180) + (20 + 13 + 167)


def test_a_stage_that_reads_other_pixels_is_refused() -> None:
    cache = PrefixCache(make_env("PongNoFrameskip-v4"))
    other = VisionStage(STAGE.kernels, crop_top=30)
    with pytest.raises(DtccError, match="prefix sharing"):
        cache.play(pipeline_act(other, paddle_tree()), 0, 10)


def test_frame_skip_games_emulate_every_step() -> None:
    # -v4 ids draw each step's frame skip from the seeded generator: no two seeds share.
    assert PairWorker("Boxing-v4").cache is None


def test_the_scanner_reports_the_pixels_each_frame_changed() -> None:
    frames = recorded("BoxingNoFrameskip-v4", 60)
    stage = random_stage(3)
    scanner = stage.scanner(frames[0])
    before = np.zeros((96, 96, 3), dtype=np.uint8)
    for frame in frames:
        scanner.coordinates(frame)
        seen = scanner.changes()
        assert seen is not None
        image = stage.preprocess(frame)
        moved = np.flatnonzero((image != before).any(axis=2))
        assert np.array_equal(seen[0], moved)
        assert np.array_equal(seen[1], image.reshape(-1, 3)[moved])
        before = image
    scanner.numpy_coordinates(frames[0])
    assert scanner.changes() is None


def test_the_cache_restores_the_state_a_plain_episode_reaches() -> None:
    env = make_env("PongNoFrameskip-v4")
    cache = PrefixCache(env, every=10)
    job = PairJob(_kernels(4), paddle_tree(), (0,), 95)
    cache.play(pipeline_act(stage_of(job.kernels), job.tree), 0, 95)
    branch = next(iter(cache.root.children.values())) if cache.root else None
    assert branch is not None and sorted(branch.snapshots) == [10, 20, 30, 40, 50, 60, 70,
                                                                80, 90, 95]
    cache._restore(branch, 37)  # snapshot 30, then 7 steps replayed
    ram = env.unwrapped.ale.getRAM().copy()
    env2 = make_env("PongNoFrameskip-v4")
    env2.reset(seed=0)
    for a in branch.actions[:37]:
        env2.step(a)
    assert np.array_equal(ram, env2.unwrapped.ale.getRAM())
    env.close()
    env2.close()
