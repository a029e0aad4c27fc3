"""The vision stage on real ALE frames: preprocessing, kernels, argmax, fast path ≡ definition."""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.errors import DtccError
from dtcc.kinds.vision.stage import SCALE, VisionStage, quantise, source_index
from dtcc.tasks.atari import (
    ATARI_TASKS,
    action_names,
    atari_task,
    make_env,
    reset_episode,
    run_episode,
)
from tests.kinds.vision.helpers import colour_kernel, random_stage, recorded

GAMES = ("PongNoFrameskip-v4", "BowlingNoFrameskip-v4", "BoxingNoFrameskip-v4")


def test_tasks_have_the_thesis_action_counts_and_caps() -> None:
    assert {t.n_actions for t in ATARI_TASKS.values() if t.id.startswith("Pong")} == {4}
    assert atari_task("BoxingNoFrameskip-v4").n_actions == 6
    assert atari_task("Bowling-v4").train_cap == 5000
    assert atari_task("PongNoFrameskip-v4").train_cap is None
    with pytest.raises(DtccError, match="unknown Atari task"):
        atari_task("Breakout-v4")
    env = make_env("PongNoFrameskip-v4")
    assert action_names(env, 4) == ("NOOP", "FIRE", "RIGHT", "LEFT")
    total, steps = run_episode(env, lambda f: 0, 3, max_steps=25)
    env.close()
    assert steps == 25 and total == 0.0


@pytest.mark.parametrize("game", ["Boxing-v4", "PongNoFrameskip-v4"])
def test_the_soft_reset_plays_the_episode_a_seeded_reset_plays(game: str) -> None:
    env = make_env(game)

    def play(first: np.ndarray) -> list[bytes]:
        draw = np.random.default_rng(5)
        frames = [first.tobytes()]
        for _ in range(150):
            frame, *_ = env.step(int(draw.integers(4)))
            frames.append(frame.tobytes())
        return frames

    hard = [play(env.reset(seed=s)[0]) for s in (1, 2)]
    soft = [play(reset_episode(env, s)) for s in (1, 2, 1)]
    env.close()
    assert soft == [*hard, hard[0]]
    if game == "Boxing-v4":  # stochastic frame skip: the seed matters
        assert hard[0] != hard[1]


@pytest.mark.parametrize("game", ["BoxingNoFrameskip-v4", "Boxing-v4"])
def test_many_episodes_later_a_reset_still_starts_the_seeded_game(game: str) -> None:
    # The console keeps state across ALE's plain reset: Boxing's 16th plain reset after a
    # load started another game (the same actions then diverged at frame 38, and over
    # 1 500 frames scored +2 instead of -2), so a worker's results depended on how many
    # episodes it had played before.
    env = make_env(game)

    def play(first: np.ndarray) -> list[bytes]:
        draw = np.random.default_rng(4)
        frames = [first.tobytes()]
        for _ in range(60):
            frame, *_ = env.step(int(draw.integers(6)))
            frames.append(frame.tobytes())
        return frames

    hard = play(env.reset(seed=3)[0])
    soft = [play(reset_episode(env, 3)) for _ in range(20)]
    env.close()
    assert all(frames == hard for frames in soft)


def test_resize_is_nearest_pixel_centre_with_gaps_of_one_pixel_at_most() -> None:
    rows, cols = source_index(96, 175), source_index(96, 160)
    assert rows[0] == 0 and rows[-1] == 174 and cols[:4] == [0, 2, 4, 5]
    assert max(b - a for a, b in zip(rows, rows[1:], strict=False)) <= 2
    assert max(b - a for a, b in zip(cols, cols[1:], strict=False)) <= 2
    frame = recorded("PongNoFrameskip-v4", 1)[0]
    stage = random_stage(0)
    image = stage.preprocess(frame)
    assert image.shape == (96, 96, 3) and image.dtype == np.uint8
    assert np.array_equal(image[10, 7], frame[35 + rows[10], cols[7]])


def test_quantise_clips_and_rounds_half_to_even() -> None:
    genome = np.zeros(75)
    genome[0], genome[1], genome[2] = 100.0, 0.5 / SCALE, 1.5 / SCALE
    q = quantise(genome, 1)
    assert q[0, 0, 0, 0] == 8 * SCALE and q[0, 0, 0, 1] == 0 and q[0, 0, 0, 2] == 2
    with pytest.raises(DtccError, match="150 numbers"):
        quantise(np.zeros(10), 2)


def test_a_green_kernel_finds_the_players_paddle_on_real_pong_frames() -> None:
    # The player's paddle is the only green object (thesis Figure 5.6a: x_r = 82).
    green = colour_kernel((-1.0, 1.0, -1.0))
    stage = VisionStage(green[None])
    for frame in recorded("PongNoFrameskip-v4", 300)[60::10]:
        x, y = stage.coordinates(frame)
        assert 79 <= x <= 84, x
        window = stage.preprocess(frame)[y:y + 5, x:x + 5].reshape(-1, 3).tolist()
        assert [92, 186, 92] in window


def test_ties_go_to_the_first_maximum_in_row_major_order() -> None:
    stage = VisionStage(np.zeros((2, 5, 5, 3), dtype=np.int64))
    frame = recorded("BowlingNoFrameskip-v4", 1)[0]
    assert stage.coordinates(frame) == (0, 0, 0, 0)
    assert stage.scanner(frame).coordinates(frame) == (0, 0, 0, 0)


@pytest.mark.parametrize("game", GAMES)
@pytest.mark.parametrize("face", ["coordinates", "numpy_coordinates"])
def test_the_sparse_scanner_equals_the_75_tap_definition(game: str, face: str) -> None:
    """Both scanners (numba loop, numpy) give the definition's coordinates, frame by frame."""
    frames = recorded(game, 400)
    for seed in range(3):
        stage = random_stage(seed)
        scanner = stage.scanner(frames[0])
        for frame in frames[::8]:
            assert getattr(scanner, face)(frame) == stage.coordinates(frame)


def test_the_scanner_uses_the_numba_loop() -> None:
    """The ``atari`` extra brings numba, so evaluations run the compiled scanner."""
    from dtcc.tasks import vision_scan as module
    from dtcc.tasks.vision_kernel import scan

    assert module._SCAN is scan


def test_the_response_is_the_integer_correlation() -> None:
    frame = recorded("BoxingNoFrameskip-v4", 30)[-1]
    stage = random_stage(5, k=1)
    image = stage.preprocess(frame).astype(np.int64)
    response = stage.response(stage.preprocess(frame))
    q = stage.kernels[0]
    for y, x in ((0, 0), (40, 17), (91, 91)):
        assert response[0, y, x] == int((q * image[y:y + 5, x:x + 5]).sum())
    best = int(np.argmax(response[0]))
    assert stage.coordinates(frame) == (best % 92, best // 92)


def test_stage_json_round_trips_and_refuses_bad_shapes() -> None:
    stage = random_stage(2)
    again = VisionStage.from_json(stage.to_json())
    assert np.array_equal(again.kernels, stage.kernels)
    bad = stage.to_json()
    bad["kernels"][0] = bad["kernels"][0][:74]
    with pytest.raises(DtccError, match="75 integers"):
        VisionStage.from_json(bad)
    with pytest.raises(DtccError, match="210 x 160 x 3"):
        stage.coordinates(np.zeros((210, 160), dtype=np.uint8))
