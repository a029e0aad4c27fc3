"""The one generational loop every run kind drives: step, log, checkpoint, report, stop.

A run kind supplies a :class:`Generations` object (its Search and Evaluator composed: one
call runs one generation) and this loop does the rest the same way for all of them: a
checkpoint after every generation, the wall-clock column carried across resumes, progress
callbacks, and Ctrl-C handling (the first finishes the generation and its checkpoint, the
second stops at once). A checkpoint is written after the first generation of a session, then
whenever ``CHECKPOINT_SECONDS`` have passed since the last one, and after the last
generation or a requested stop: with the native backend a CartPole generation takes ~0.1 s
and writing its population as JSON every time cost a fifth of the run, while a hard kill
now loses at most those seconds of work (``--resume`` continues from the last checkpoint).
Because every random draw of a kind is keyed by (seed, generation, individual), a resumed
run ends identical to an uninterrupted one.
"""

from __future__ import annotations

import signal
import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass, field
from types import FrameType
from typing import Any, Generic, Protocol, TypeVar

from dtcc.errors import DtccError
from dtcc.run.rundir import LogRows, RunDir

__all__ = ["CHECKPOINT_SECONDS", "Generations", "Reporter", "RunOutcome", "StopFlag", "drive"]

CHECKPOINT_SECONDS = 2.0
"""Most seconds of finished generations a hard kill (SIGKILL, power loss) can lose."""

B = TypeVar("B")


@dataclass
class RunOutcome(Generic[B]):
    """How a search ended: its directory, its best, whether it finished, and its log."""

    run_dir: RunDir
    best: B | None
    finished: bool
    rows: LogRows = field(default_factory=list)


class Generations(Protocol):
    """One run kind's generation step: its search and evaluator, composed."""

    per_generation: int
    """Evaluations a generation makes (an estimate is fine): the progress display's unit."""

    def done(self) -> int:
        """Generations completed (0 before the initial population is evaluated)."""

    def step(self, executor: Executor, on_result: Callable[[int], None]) -> dict[str, Any]:
        """Run the next generation; its log row (the loop adds generation and seconds)."""

    def state(self) -> dict[str, Any]:
        """Everything needed to continue exactly, as plain JSON."""

    def summary(self, row: dict[str, Any]) -> str:
        """A short progress text for a log row, e.g. ``best 500.00  mean 212.3``."""


class Reporter:
    """Progress callbacks; the CLI draws them, tests and library callers leave them silent."""

    def start(self, total: int, done: int, per_generation: int) -> None:
        """Called once: generations to run in all, already done, evaluations each."""

    def evaluated(self, count: int) -> None:
        """Called as evaluations of the current generation finish."""

    def generation(self, row: dict[str, Any], summary: str) -> None:
        """Called after each generation (after its checkpoint, when one was due)."""

    def stop(self) -> None:
        """Called when the loop ends, normally or not."""

    def note(self, text: str) -> None:
        """A one-off line about the run (e.g. a long one-time preparation)."""


class StopFlag:
    """First Ctrl-C: finish this generation and its checkpoint; second: stop now."""

    def __init__(self) -> None:
        self.requested = False
        self._previous: Any = None

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __enter__(self) -> StopFlag:
        try:
            self._previous = signal.signal(signal.SIGINT, self._handle)
        except ValueError:  # not the main thread: no signal handling
            self._previous = None
        return self

    def __exit__(self, *exc: object) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)


def drive(steps: Generations, run_dir: RunDir, rows: LogRows, total: int,
          executor: Callable[[], Executor], reporter: Reporter | None = None,
          clock: Callable[[], float] = time.monotonic,
          checkpoint_every: float = CHECKPOINT_SECONDS) -> bool:
    """Run generations until ``total`` are done or Ctrl-C; whether the run finished.

    ``rows`` (the log so far, from the checkpoint) is extended in place. ``executor``
    builds the executor only now, so workers fork after everything they inherit is ready.
    """
    reporter = reporter or Reporter()
    if len(rows) != steps.done():
        raise DtccError(str(run_dir.checkpoint), f"corrupted checkpoint (its log has "
                        f"{len(rows)} rows but its search is at generation {steps.done()})")
    elapsed0 = float(rows[-1]["seconds"]) if rows else 0.0
    started = clock()
    saved_at: float | None = None
    unsaved = False
    reporter.start(total, len(rows), steps.per_generation)
    try:
        with StopFlag() as stop, executor() as pool:
            while len(rows) < total and not stop.requested:
                generation = len(rows)
                row = {"generation": generation, **steps.step(pool, reporter.evaluated)}
                now = clock()
                row["seconds"] = round(elapsed0 + now - started, 3)
                rows.append(row)
                unsaved = True
                if saved_at is None or now - saved_at >= checkpoint_every:
                    run_dir.save(steps.state(), rows)
                    saved_at, unsaved = now, False
                reporter.generation(row, steps.summary(row))
            if unsaved:  # the last generation, or the one a Ctrl-C let finish
                run_dir.save(steps.state(), rows)
    finally:
        reporter.stop()
    return len(rows) >= total
