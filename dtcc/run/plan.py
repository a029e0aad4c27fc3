"""Open, drive and release a run directory: what every run kind does around its generations.

Each kind used to carry its own copy of this (open the directory, rebuild the search from
the checkpoint, drive the loop with its evaluator's executor, release the lock), and the
copies drifted: one counted generations differently, one finished a run a Ctrl-C had
stopped. A kind now describes its run as a :class:`Plan` and :func:`run_plan` does the rest
the same way for all of them. ``generations`` is always the number of generations *after*
the initial population, so the loop runs ``generations + 1`` of them.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Generic, Protocol, TypeVar

from dtcc.run.executor import make_executor
from dtcc.run.loop import Generations, Reporter, RunOutcome, drive
from dtcc.run.rundir import Legacy, RunDir, Saved
from dtcc.run.scheduler import current_scheduler

__all__ = ["BestKeeping", "Plan", "run_plan"]


class BestKeeping(Generations, Protocol):
    """Generations that also keep the run's best so far (any type the kind chooses)."""

    @property
    def best(self) -> Any:
        """The best so far (None before there is one)."""


G = TypeVar("G", bound=BestKeeping)


@dataclass(frozen=True)
class Plan(Generic[G]):
    """One run of a kind: its identity in the directory, its search and its evaluator."""

    kind: str
    """The checkpoint's ``kind`` field: a resume of another kind's directory is refused."""
    config_text: str
    """The resolved configuration as TOML (written to ``config.toml``)."""
    fingerprint: str
    """The configuration minus what may change on resume (workers, length, output)."""
    generations: int
    """Generations after the initial population (``[run] generations``, every kind)."""
    workers: int
    """Worker processes (or a ``local`` Dask cluster's size)."""
    build: Callable[[Saved | None], G]
    """The kind's Search and best, fresh (None) or from the checkpoint's state."""
    evaluator: Callable[..., Callable[[Any], Any]]
    """Evaluator factory, called once in each worker with ``evaluator_args``."""
    evaluator_args: tuple[Any, ...]
    legacy: Legacy | None = None
    """Reader of an older checkpoint format, if the kind has one."""
    prepare: Callable[[Reporter], object] | None = None
    """Called once the directory is locked, before workers fork (e.g. compile kernels);
    it may tell the reporter what takes long."""


def run_plan(plan: Plan[G], run_dir: RunDir, *, resume: bool, force: bool,
             reporter: Reporter | None = None,
             clock: Callable[[], float] = time.monotonic) -> RunOutcome[Any]:
    """Run (or resume) ``plan`` into ``run_dir``; the outcome says whether it finished."""
    saved = run_dir.open(plan.kind, plan.config_text, plan.fingerprint, resume=resume,
                         force=force, legacy=plan.legacy)
    try:
        if plan.prepare is not None:
            plan.prepare(reporter or Reporter())
        steps = plan.build(saved)
        rows = list(saved.rows) if saved else []
        if plan.workers > 1 and current_scheduler() is None:  # forking takes a while
            (reporter or Reporter()).note(f"starting {plan.workers} worker processes")
        finished = drive(steps, run_dir, rows, plan.generations + 1,
                         lambda: make_executor(plan.workers, plan.evaluator,
                                               plan.evaluator_args), reporter, clock)
    finally:
        run_dir.release()
    return RunOutcome(run_dir, steps.best, finished, rows)
