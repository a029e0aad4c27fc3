"""Where a run's evaluations go: the scheduler a caller chose, and the batching executor type.

Kept apart from ``dtcc.run.executor`` so that the Dask executor, which that module imports
only when a scheduler is set, depends on this small module and not back on its importer.
"""

from __future__ import annotations

import socket
from abc import abstractmethod
from collections.abc import Callable, Iterator
from concurrent.futures import Executor
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Any
from urllib.parse import urlsplit

from dtcc.errors import DtccError

__all__ = ["BatchExecutor", "Scheduler", "current_scheduler", "probe", "use_scheduler"]

PROBE_SECONDS = 3.0
"""How long ``probe`` waits for a scheduler's port to accept a connection."""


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


def probe(address: str, timeout: float = PROBE_SECONDS) -> None:
    """Refuse, in one line and within ``timeout``, a ``tcp://`` scheduler nobody listens at.

    Dask's client retries an unreachable address for its whole connect timeout and then
    raises from deep inside; a run should learn this before its directory is touched.
    Other protocols (``tls://``, ``ucx://``...) and ``local`` are left to Dask.
    """
    if address == "local" or not address.startswith("tcp://"):
        return
    try:
        parts = urlsplit(address)
        host, port = parts.hostname, parts.port
    except ValueError as exc:
        raise DtccError(address, f"not a scheduler address ({exc})") from None
    if not host or port is None:
        raise DtccError(address, "not a scheduler address: expected tcp://HOST:PORT")
    try:
        with socket.create_connection((host, port), timeout=timeout):
            return
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise DtccError(address, f"cannot reach the Dask scheduler ({reason})") from None
