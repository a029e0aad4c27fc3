"""Team episodes hold their random draws a chunk at a time (issue 25, item 13).

The draws once filled ``(max_cycles + 1, 12)`` arrays per block up front, per episode (the
native backend: for every episode at once), so ``--max-cycles`` at its limit cost 58 MB an
episode. Now memory follows the episode, and the stream is the one drawn up front: the
chunked blocks equal one call of the real generator, and both backends give, across chunk
boundaries, the figures the up-front code gave (pinned from it).
"""

from __future__ import annotations

import copy
import tracemalloc
from typing import Any

import numpy as np
import pytest

from dtcc.kinds.team.draws import CHUNK, EpisodeDraws
from dtcc.kinds.team.episode import EpisodeResult, Member, run_episode
from dtcc.kinds.team.evaluate import TeamEvaluator
from dtcc.kinds.team.iql import IQLParams
from dtcc.tasks.battlefield import MAX_CYCLES, get_task

pytest.importorskip("magent2")

_MB = 2**20


def _held(draws: EpisodeDraws) -> list[np.ndarray]:
    """Every block's rows to the time limit, advancing through the chunks."""
    parts: list[list[np.ndarray]] = [[], [], []]
    while True:
        for part, block in zip(parts, (draws.explore, draws.wander, draws.foes), strict=True):
            part.append(block.rows)
        try:
            draws.advance()
        except IndexError:
            return [np.concatenate(p) for p in parts]


@pytest.mark.parametrize("cycles", [1, CHUNK - 1, CHUNK, CHUNK + 1, 3 * CHUNK + 7])
def test_chunked_draws_are_the_up_front_draws(cycles: int) -> None:
    """Same numbers, same order, and the generator ends where the up-front calls left it."""
    task = get_task("battlefield", cycles)
    rng = np.random.default_rng(cycles)
    rng.integers(2**31)  # the episode seed: leaves half a word in the bit generator
    old = copy.deepcopy(rng)
    size = (cycles + 1, len(task.team))
    expected = [old.random(size), old.integers(task.n_actions, size=size),
                old.integers(task.n_foe_actions, size=(size[0], len(task.opponents)))]
    draws = EpisodeDraws.of(rng, task)
    assert rng.bit_generator.state == old.bit_generator.state
    for got, want in zip(_held(draws), expected, strict=True):
        assert got.dtype == want.dtype and np.array_equal(got, want)
    with pytest.raises(IndexError):
        draws.advance()


def _peak(run: Any) -> int:
    tracemalloc.start()
    try:
        run()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_a_python_episode_holds_a_chunk_not_its_time_limit() -> None:
    """An episode that ends after 5 steps under a 100 000-step limit (86 MB before)."""
    env = get_task("battlefield", 5).make_env()
    task = get_task("battlefield", MAX_CYCLES)
    out: list[EpisodeResult] = []
    try:
        peak = _peak(lambda: out.append(run_episode(env, task, [Member(None, None)] * 12, 1,
                                                    np.random.default_rng(0), False)))
    finally:
        env.close()
    assert out[0].steps == 5
    assert peak < 5 * _MB


def test_native_episodes_hold_a_chunk_not_their_time_limit() -> None:
    """Two random-team episodes of 100 000 steps (115 MB before, 58 MB per episode)."""
    native = pytest.importorskip("dtcc.kinds.team.native.evaluate")
    evaluator = native.NativeTeamEvaluator("battlefield", MAX_CYCLES, IQLParams())
    team = [Member(None, None)] * 12
    evaluator.play(team, np.random.SeedSequence(1), 1, False)  # compile outside the count
    out: list[list[EpisodeResult]] = []
    peak = _peak(lambda: out.append(evaluator.play(team, np.random.SeedSequence(1), 2, False)))
    assert [r.steps for r in out[0]] == [MAX_CYCLES, MAX_CYCLES]
    assert peak < 5 * _MB


_PINNED = [(600, 0, 14400, False, -305.50001105014235),
           (600, 0, 14400, False, -298.7000108361244),
           (600, 4, 12310, False, -12.100001097656786),
           (600, 5, 11804, False, 5.999998366460204)]
"""Steps, kills, agent-steps, completed and summed returns the up-front code gave (600-step
episodes: two chunks): two random-team episodes, then two of the chasing team learning."""


def _figures(evaluator: TeamEvaluator, native: bool) -> tuple[list[tuple[Any, ...]], float]:
    from tests.kinds.team.test_native_backend import _team

    rand = evaluator.play([Member(None, None)] * 12, np.random.SeedSequence(5), 2, False)
    team = _team(native)
    fight = evaluator.play(team, np.random.SeedSequence(11), 2, True)
    rows = [(r.steps, r.kills, r.agent_steps, r.completed, sum(r.returns))
            for r in rand + fight]
    q = sum(sum(row) for m in team if m.learner is not None for row in m.learner.q)
    return rows, q


@pytest.mark.parametrize("native", [False, True], ids=["pettingzoo", "native"])
def test_both_backends_give_the_up_front_figures_across_chunks(native: bool) -> None:
    evaluator: TeamEvaluator
    if native:
        module = pytest.importorskip("dtcc.kinds.team.native.evaluate")
        evaluator = module.NativeTeamEvaluator("battlefield", 600, IQLParams())
    else:
        evaluator = TeamEvaluator("battlefield", 600, IQLParams())
    try:
        rows, q = _figures(evaluator, native)
    finally:
        evaluator.close()
    assert rows == _PINNED
    assert q == -1991.4561885209591
