"""The Executor seam: where evaluations run (this process, local worker processes, Dask).

A run kind only ever calls ``make_executor(workers, factory, args)`` and
``map_jobs(executor, jobs)``. Each worker builds its heavy state (environment, tree cache,
data table) once, through ``factory(*args)``, and keeps it for every job it is given; results
come back in job order, so the outcome does not depend on the number of workers. Another
engine plugs in by returning a ``concurrent.futures.Executor`` from ``make_executor`` (a
:class:`BatchExecutor` if it maps batches itself); no run kind changes.

Where the jobs run is the caller's choice, not the run kind's: inside
``use_scheduler(Scheduler(address))`` (what ``dtcc evolve --scheduler`` sets) ``make_executor``
returns a Dask executor (``dtcc.run.dask_executor``) instead of local processes, and the run's
configuration, its fingerprint and its results stay what they are without it.

Workers never outlive their run: each asks the kernel to kill it when its parent dies
(``PR_SET_PDEATHSIG`` on Linux) and also watches its parent's pid, so a SIGKILLed ``dtcc
evolve`` leaves no idle processes behind (and no worker keeps the run directory's lock). The
worker processes of a ``LocalCluster`` that dtcc starts exit on their own when it dies (Dask's
nanny pipe) and the cluster is closed with the executor.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from typing import Any, TypeVar

from dtcc.run.scheduler import BatchExecutor, Scheduler, current_scheduler, use_scheduler

__all__ = ["BatchExecutor", "Scheduler", "SerialExecutor", "current_scheduler", "guided_chunks",
           "make_executor", "map_jobs", "use_scheduler"]

T = TypeVar("T")

# The worker object of this process (built by _initialise in each worker process, or in the
# parent for the serial executor).
_WORKER: Callable[[Any], Any] | None = None


def _initialise(factory: Callable[..., Callable[[Any], Any]], args: tuple[Any, ...]) -> None:
    # Ctrl-C belongs to the parent, which finishes the generation and checkpoints; a worker
    # dying on SIGINT mid-job would lose that generation.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(os.getppid())
    global _WORKER
    _WORKER = factory(*args)


def _die_with_parent(parent: int) -> None:
    """End this worker when ``parent`` is gone, however it died."""
    if sys.platform == "linux":
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, name="dtcc-parent-watch", daemon=True).start()


def _run(job: Any) -> Any:
    if _WORKER is None:
        raise RuntimeError("worker used before its initialiser ran")
    return _WORKER(job)


def _run_chunk(jobs: list[Any]) -> list[Any]:
    return [_run(job) for job in jobs]


class SerialExecutor(Executor):
    """Runs every job at submission, in this process; the default for one worker."""

    def __init__(self, factory: Callable[..., Callable[[Any], Any]], args: tuple[Any, ...]):
        self._worker = factory(*args)

    def run(self, job: Any) -> Any:
        """Run one job on this executor's worker."""
        return self._worker(job)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Release the worker's resources (its environment) if it has a ``close``."""
        close = getattr(self._worker, "close", None)
        if callable(close):
            close()

    def submit(self, fn: Callable[..., T], /, *args: Any, **kwargs: Any) -> Future[T]:
        """Run ``fn`` now; a job sent through ``_run`` uses this executor's own worker."""
        future: Future[T] = Future()
        try:
            if fn is _run:
                future.set_result(self._worker(*args))
            else:
                future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # the caller sees it from future.result()
            future.set_exception(exc)
        return future


def make_executor(
    workers: int, factory: Callable[..., Callable[[Any], Any]], args: tuple[Any, ...]
) -> Executor:
    """An executor whose workers each hold ``factory(*args)``, built once per process.

    Inside ``use_scheduler`` it is a Dask executor; ``workers`` is then the size of a
    ``"local"`` cluster (a remote cluster has the workers it has).
    """
    scheduler = current_scheduler()
    if scheduler is not None:
        from dtcc.run.dask_executor import DaskExecutor  # only runs on Dask import it

        return DaskExecutor(scheduler, workers, factory, args)
    if workers <= 1:
        return SerialExecutor(factory, args)
    context = multiprocessing.get_context("spawn" if _threads_unsafe() else "fork")
    return ProcessPoolExecutor(
        max_workers=workers, mp_context=context, initializer=_initialise,
        initargs=(factory, args),
    )


def _threads_unsafe() -> bool:
    # fork is fast and fine on Linux for our single-threaded parent; elsewhere use spawn.
    return sys.platform != "linux"


def guided_chunks(n: int, workers: int) -> list[tuple[int, int]]:
    """``(start, stop)`` of the chunks ``n`` jobs go out in: large first, single jobs last.

    Each chunk is the rest's share of ``2 * workers``: a round trip per chunk, not per
    job (an early CartPole evaluation costs about as much as its IPC), about ``2 * workers
    * ln(n)`` chunks in all, and the last ones small enough that no worker idles long
    while another finishes the generation (equal chunks of 7 left up to a chunk of
    500-step episodes to one worker).
    """
    chunks, start = [], 0
    while start < n:
        size = max(1, -(-(n - start) // (2 * workers)))
        chunks.append((start, start + size))
        start += size
    return chunks


def map_jobs(
    executor: Executor,
    jobs: Sequence[Any] | Iterable[Any],
    on_result: Callable[[int], None] | None = None,
) -> list[Any]:
    """Run jobs on the executor's workers and return their results in job order.

    ``on_result(1)`` is called as each result arrives (in order), for progress displays.
    """
    if isinstance(executor, BatchExecutor):
        return executor.map_ordered(list(jobs), on_result)
    results = []
    if isinstance(executor, SerialExecutor):
        for job in jobs:
            results.append(executor.run(job))
            if on_result is not None:
                on_result(1)
        return results
    batch = list(jobs)
    workers = getattr(executor, "_max_workers", 2) or 2
    futures = [executor.submit(_run_chunk, batch[start:stop])
               for start, stop in guided_chunks(len(batch), workers)]
    for future in futures:
        done = future.result()
        results.extend(done)
        if on_result is not None:
            on_result(len(done))
    return results
