"""The chapter-5 Atari tasks through ``ale-py`` (its wheels ship the ROMs).

Each task is a gymnasium id with the thesis' decision-module action count: the tree picks
one of the *first* ``n_actions`` of the game's minimal action set (Pong 4, Bowling 4,
Boxing 6). ``NoFrameskip-v4`` ids step one frame per action; the ``-v4`` ids repeat each
action for 2-4 frames drawn from the environment's seeded generator. No v4 id has sticky
actions, so an episode is a pure function of its reset seed and the policy. Bowling
episodes are capped at 5 000 steps during evolution (the thesis' cap), not at test.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import ConfigError

__all__ = ["ATARI_TASKS", "FRAME_SHAPE", "AtariTask", "Frame", "action_names", "atari_task",
           "make_env", "reset_episode", "run_episode"]

Frame = NDArray[np.uint8]
"""One observation: 210 rows x 160 columns x 3 channels (RGB), as ALE gives it."""

FRAME_SHAPE: Final = (210, 160, 3)


@dataclass(frozen=True, slots=True)
class AtariTask:
    """One Atari game as the pipelines see it."""

    id: str
    n_actions: int
    """The first n actions of the minimal action set the tree may choose."""
    train_cap: int | None
    """Step cap of an episode during evolution (None: the game's own end)."""
    thesis: str
    """Table 5.2's test score for this id, for reports."""


def _tasks() -> dict[str, AtariTask]:
    found: dict[str, AtariTask] = {}
    rows = (("Pong", 4, None, "21.00 ± 0.00", "-6.97"),
            ("Bowling", 4, 5000, "220.2 ± 18.0", "189.7"),
            ("Boxing", 6, None, "92.78 ± 3.09", "48.59"))
    for game, n, cap, nofs, fs in rows:
        found[f"{game}NoFrameskip-v4"] = AtariTask(f"{game}NoFrameskip-v4", n, cap, nofs)
        found[f"{game}-v4"] = AtariTask(f"{game}-v4", n, cap, fs)
    return found


ATARI_TASKS: Final = _tasks()


def atari_task(env_id: str) -> AtariTask:
    """The task of ``env_id``, or one clear error naming the known ids."""
    task = ATARI_TASKS.get(env_id)
    if task is None:
        raise ConfigError("task.env", f"unknown Atari task {env_id!r} (known: "
                                      f"{', '.join(sorted(ATARI_TASKS))})")
    return task


def make_env(env_id: str) -> Any:
    """A gymnasium environment of ``env_id`` (ale-py registered on first use).

    ALE's banner and ROM notices go to stderr at Info level; a ``--quiet`` run (and a
    JSON consumer of ``dtcc test``) should not see them, so only errors are logged.
    """
    import ale_py
    import gymnasium as gym

    ale_py.ALEInterface.setLoggerMode(ale_py.LoggerMode.Error)
    gym.register_envs(ale_py)
    return gym.make(env_id)


def action_names(env: Any, n_actions: int) -> tuple[str, ...]:
    """The names of the first ``n_actions`` minimal actions (Pong: NOOP FIRE RIGHT LEFT)."""
    names = env.unwrapped.get_action_meanings()
    return tuple(str(n) for n in names[:n_actions])


def reset_episode(env: Any, seed: int) -> Frame:
    """The first frame of the episode of ``seed``: what ``env.reset(seed=seed)`` gives.

    ``reset(seed=...)`` reloads the ROM (about half a second here), and a plain ``reset``
    does not reach the same state: the console keeps state across ``reset_game`` (in
    Boxing the 16th plain reset after a load starts a different game, which plays the same
    actions to another score). So the first reset of an environment is a seeded one, whose
    emulator state is kept (``cloneState``); every later episode re-seeds the environment's
    generators (``seed_game``: the frame-skip draws of ``-v4``) and restores that state.
    Without sticky actions ALE's own generator is never drawn, so this is the seeded reset
    of ``seed`` exactly (a test checks it frame by frame, after many episodes); in
    ``NoFrameskip`` games the seed changes nothing: a deterministic pipeline plays the
    same episode every time.
    """
    base = env.unwrapped
    start = getattr(base, "_dtcc_start", None)
    if start is None:
        frame, _ = env.reset(seed=int(seed))
        base._dtcc_start = (base.ale.cloneState(), frame.copy())
        return frame  # type: ignore[no-any-return]
    base.seed_game(int(seed))
    base.ale.restoreState(start[0])
    return start[1].copy()  # type: ignore[no-any-return]


def run_episode(env: Any, act: Callable[[Frame], int], seed: int,
                max_steps: int | None = None,
                on_frame: Callable[[Frame], None] | None = None) -> tuple[float, int]:
    """One episode from ``reset(seed=seed)``: its undiscounted return and its steps.

    ``act`` maps the raw frame to an action index (< the task's ``n_actions``).
    """
    frame = reset_episode(env, seed)
    total, steps = 0.0, 0
    while max_steps is None or steps < max_steps:
        if on_frame is not None:
            on_frame(frame)
        frame, reward, terminated, truncated, _ = env.step(act(frame))
        total += float(reward)
        steps += 1
        if terminated or truncated:
            break
    return total, steps
