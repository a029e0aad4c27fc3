"""Prefix sharing: episodes that begin with the same actions are emulated once.

A ``NoFrameskip-v4`` episode is a pure function of its actions: every episode starts from
the same emulator state (``dtcc.tasks.atari.reset_episode`` restores it) and ALE draws no
random numbers without sticky actions. So two evaluations whose pipelines choose the same
actions for their first k frames see the same k frames, rewards and ends, and a run's
evaluations often do: in the quick runs 59 % (Pong), 84 % (Bowling) and 18 % (Boxing) of
the emulated frames repeated an earlier evaluation's (``benchmarks/vision_prefix.py``).

:class:`PrefixCache` keeps the episodes a worker played as a trie of branches. A branch
holds, for each step it covers, the action taken, the reward, whether the episode ended,
and the change it made to the pixels the vision stage reads (the 96 x 96 pixels of the
crop and resize, as sparse index/value pairs), plus an ALE ``cloneState`` every
``every`` steps and at its end. An episode walks the trie: at each step the pipeline
decides from the frame rebuilt from those changes (the scanner reads only those pixels,
so it computes exactly what it would from the emulated frame); while its action is one
the trie knows, nothing is emulated. At the first action the trie does not know, the
latest snapshot on the path is restored, the few steps since it are replayed, and the
episode goes on in the emulator as a new branch. Results are those of plain emulation,
exactly (``tests/kinds/vision`` compares them job by job; ``benchmarks/vision_speed.py``
asserts it on a quick run's jobs).

Memory is bounded: when the trie's estimated size passes ``budget`` bytes it is dropped
and starts again empty (the results do not change, only what is saved).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import DtccError
from dtcc.kinds.vision.stage import CHANNELS, FRAME_COLS, FRAME_ROWS, VisionStage, source_index
from dtcc.tasks.atari import Frame, reset_episode

__all__ = ["PrefixCache", "shares_prefixes"]

try:
    from dtcc.tasks.vision_kernel import sample_changes as _CHANGES
except ImportError:  # numba absent: numpy finds the changes
    _CHANGES = None

SNAPSHOT_BYTES = 8192
"""Estimated size of one ALE state (7.7 kB pickled)."""


def shares_prefixes(env_id: str) -> bool:
    """Whether an episode of ``env_id`` is a function of its actions alone (no frame skip)."""
    return "NoFrameskip" in env_id


class Pipeline(Protocol):
    """A pipeline as the evaluator plays it: frame -> action, with its stage and scanner."""

    stage: VisionStage

    scanner: Any
    """``dtcc.tasks.vision_scan.Scanner`` or None (its ``changes`` are reused if it has them)."""

    def __call__(self, frame: Frame) -> int: ...


@dataclass
class Branch:
    """Steps ``start`` .. ``start + len(actions) - 1`` of the episodes through it."""

    start: int
    parent: Branch | None
    actions: list[int] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    ends: list[bool] = field(default_factory=list)
    changes: list[tuple[NDArray[np.uint16], NDArray[np.uint8]]] = field(default_factory=list)
    snapshots: dict[int, Any] = field(default_factory=dict)
    """State index (steps taken) -> ALE state after that many steps."""
    children: dict[tuple[int, int], Branch] = field(default_factory=dict)
    """(state index, action) -> the branch that takes that action there."""

    def nbytes(self) -> int:
        """Estimated memory of this branch."""
        steps = sum(16 + i.nbytes + v.nbytes for i, v in self.changes)
        return 200 + 40 * len(self.actions) + steps + SNAPSHOT_BYTES * len(self.snapshots)


class PrefixCache:
    """One worker's played episodes, shared by its later evaluations (module docstring)."""

    def __init__(self, env: Any, budget: int = 256 * 2 ** 20, every: int = 50) -> None:
        self.env, self.ale, self.budget, self.every = env, env.unwrapped.ale, budget, every
        self.minimal = self.ale.getMinimalActionSet()
        stage = VisionStage(np.zeros((1, 5, 5, 3), dtype=np.int64))
        self.rows = np.asarray(source_index(stage.size, FRAME_ROWS - stage.crop_top),
                               dtype=np.int64) + stage.crop_top
        self.cols = np.asarray(source_index(stage.size, FRAME_COLS), dtype=np.int64)
        self.cells = (self.rows[:, None] * FRAME_COLS + self.cols[None, :]).reshape(-1)
        """Frame pixel (row * 160 + column) of each sampled pixel."""
        self._where = np.zeros(self.cells.size, dtype=np.int64)
        self.geometry = (stage.crop_top, stage.size)
        """The crop and size whose pixels are kept: a pipeline's stage must read those."""
        self.root: Branch | None = None
        self.start: Frame | None = None
        self.size = 0
        self.played = 0
        """Steps of every episode played."""
        self.emulated = 0
        """Steps the emulator ran for them (replays after a restore included)."""

    def saved(self) -> float:
        """The share of played steps that were not emulated."""
        return 1.0 - self.emulated / self.played if self.played else 0.0

    def _begin(self, seed: int) -> Branch:
        if self.root is None or self.size > self.budget:
            self.start = reset_episode(self.env, seed)
            self.root = Branch(0, None, snapshots={0: self.ale.cloneState()})
            self.size = self.root.nbytes()
        return self.root

    def play(self, act: Pipeline, seed: int,
             max_steps: int | None) -> tuple[float, int]:
        """``run_episode(env, act, seed, max_steps)``, through the trie."""
        if (act.stage.crop_top, act.stage.size) != self.geometry:
            raise DtccError("stage", f"prefix sharing keeps the pixels of crop and size "
                                     f"{self.geometry}, not those this pipeline reads")
        branch = self._begin(seed)
        assert self.start is not None
        view = self.start.copy()
        pixels = view.reshape(-1, CHANNELS)
        sample = np.ascontiguousarray(view[self.rows][:, self.cols])
        flat = sample.reshape(-1, CHANNELS)
        total, steps = 0.0, 0
        while max_steps is None or steps < max_steps:
            action = act(view)
            i = steps - branch.start
            if i >= len(branch.actions) or branch.actions[i] != action:
                child = branch.children.get((steps, action))
                if child is None:
                    return self._emulate(act, branch, steps, action, total, max_steps, sample)
                branch, i = child, 0
            where, values = branch.changes[i]
            pixels[self.cells[where]] = values
            flat[where] = values
            total += branch.rewards[i]
            steps += 1
            self.played += 1
            if branch.ends[i]:
                break
        return total, steps

    def _restore(self, branch: Branch, state: int) -> None:
        """Put the emulator at ``state`` steps along the path to ``branch``."""
        path, node, limit = [], branch, state
        while True:
            held = [s for s in node.snapshots if s <= limit]
            if held:
                base = max(held)
                path.append(node.actions[base - node.start:limit - node.start])
                break
            path.append(node.actions[:limit - node.start])
            assert node.parent is not None
            node, limit = node.parent, node.start
        self.ale.restoreState(node.snapshots[base])
        for part in reversed(path):
            for a in part:
                self.ale.act(self.minimal[a])
                self.emulated += 1

    def _changes(self, frame: Frame, sample: NDArray[np.uint8]
                 ) -> tuple[NDArray[np.uint16], NDArray[np.uint8]]:
        """The sampled pixels ``frame`` changed and their values (``sample`` updated)."""
        if _CHANGES is not None:
            n = _CHANGES(frame, self.rows, self.cols, sample, self._where)
            where = self._where[:n].astype(np.uint16)
        else:
            now = frame[self.rows][:, self.cols]
            where = np.flatnonzero((now != sample).any(axis=2)).astype(np.uint16)
            sample[...] = now
        return where, sample.reshape(-1, CHANNELS)[where]

    def _emulate(self, act: Pipeline, parent: Branch, steps: int, action: int, total: float,
                 max_steps: int | None, sample: NDArray[np.uint8]) -> tuple[float, int]:
        """The rest of the episode in the emulator, recorded as a new branch.

        The pipeline's scanner finds the pixels each frame changed anyway; they are taken
        from it (the last frame, which it never sees, is compared here).
        """
        self._restore(parent, steps)
        branch = Branch(steps, parent)
        parent.children[(steps, action)] = branch
        flat = sample.reshape(-1, CHANNELS)
        while True:
            frame, reward, terminated, truncated, _ = self.env.step(action)
            branch.actions.append(action)
            branch.rewards.append(float(reward))
            branch.ends.append(bool(terminated or truncated))
            total += float(reward)
            steps += 1
            self.played += 1
            self.emulated += 1
            if branch.ends[-1] or (max_steps is not None and steps >= max_steps):
                branch.changes.append(self._changes(frame, sample))
                break
            if steps % self.every == 0:
                branch.snapshots[steps] = self.ale.cloneState()
            action = act(frame)
            seen = act.scanner.changes() if act.scanner is not None else None
            if seen is None:
                branch.changes.append(self._changes(frame, sample))
            else:
                where, values = seen[0].astype(np.uint16), seen[1].copy()
                flat[where] = values
                branch.changes.append((where, values))
        if not branch.ends[-1]:
            branch.snapshots[steps] = self.ale.cloneState()
        self.size += branch.nbytes()
        return total, steps
