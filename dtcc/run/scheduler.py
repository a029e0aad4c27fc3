"""Where a run's evaluations go: the scheduler a caller chose, and the batching executor type.

Kept apart from ``dtcc.run.executor`` so that the Dask executor, which that module imports
only when a scheduler is set, depends on this small module and not back on its importer.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable, Iterator
from concurrent.futures import Executor
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Any

__all__ = ["BatchExecutor", "Scheduler", "current_scheduler", "use_scheduler"]


class BatchExecutor(Executor):
    """An executor that batches, ships and gathers a generation's jobs itself (Dask)."""

    @abstractmethod
    def map_ordered(self, jobs: list[Any], on_result: Callable[[int], None] | None) -> list[Any]:
        """Every job's result, in job order; ``on_result(n)`` as results arrive in order."""


@dataclass(frozen=True)
class Scheduler:
    """Where a run's evaluations go: a Dask scheduler's address, or ``"local"``."""

    address: str
    """``tcp://HOST:PORT`` (or any address ``distributed.Client`` takes), or ``"local"`` for a
    ``LocalCluster`` of ``workers`` processes on this machine, closed with the run."""
    announce: Callable[[str], None] | None = None
    """Told one line once connected (workers, dashboard address); None = silent."""


_SCHEDULER: ContextVar[Scheduler | None] = ContextVar("dtcc_scheduler", default=None)


@contextmanager
def use_scheduler(scheduler: Scheduler | None) -> Iterator[None]:
    """Within this block, ``make_executor`` sends jobs to ``scheduler`` (None: locally)."""
    token = _SCHEDULER.set(scheduler)
    try:
        yield
    finally:
        _SCHEDULER.reset(token)


def current_scheduler() -> Scheduler | None:
    """The scheduler ``use_scheduler`` set for this context, if any."""
    return _SCHEDULER.get()
