"""The Dask executor: a run's evaluations on a ``dask.distributed`` cluster, same answers.

What makes a cluster give the answers local processes give, and survive losing a machine:

* **State once per worker.** The run's ``factory`` and its arguments travel once, in a
  worker plugin registered under a name unique to this executor; every Dask worker (and every
  worker that joins later, or replaces a killed one) receives it from the scheduler, and each
  worker thread builds ``factory(*args)`` on its first batch and keeps it. A batch carries only
  the plugin's name and its jobs. Closing the executor removes the plugin, which releases the
  state (environments) on every worker.
* **Batches in job order.** Jobs go out in a few batches per worker thread and come back in
  job order; a job's result depends on the job alone (its seed is in it), so a batch that
  Dask re-runs elsewhere after a worker died gives the same result.
* **Loss of the scheduler** is one :class:`DtccError` naming it; the run's last checkpoint is
  the generation before, and ``--resume`` continues from it on any executor.
* ``"local"`` starts a ``LocalCluster`` (one single-threaded worker process per worker) that
  is closed on every way out of the run. Its worker processes exit when this process dies
  (Dask's nanny pipe), and ignore Ctrl-C, which belongs to this process.
"""

from __future__ import annotations

import logging
import math
import os
import signal
import threading
import time
import uuid
from collections.abc import Callable
from concurrent.futures import CancelledError, Future
from typing import Any, TypeVar

from dtcc.errors import DtccError
from dtcc.run.scheduler import BatchExecutor, Scheduler

try:
    import dask
    from distributed import Client, LocalCluster, WorkerPlugin
    from distributed import Future as DaskFuture
except ImportError as exc:  # the [dask] extra is optional
    raise DtccError("--scheduler", "needs dask.distributed; install it with "
                    "pip install 'dtcc[dask]'") from exc

__all__ = ["BATCHES_PER_THREAD", "BATCH_SECONDS", "QUIET", "DaskExecutor", "batch_size"]

T = TypeVar("T")
Factory = Callable[..., Callable[[Any], Any]]

BATCHES_PER_THREAD = (2, 16)
"""Fewest and most batches per worker thread in a generation: enough to balance uneven
evaluations and to lose little to a killed worker, few enough that the scheduler's round
trip (milliseconds) stays small against the work."""

BATCH_SECONDS = 0.2
"""Work a batch should carry at least, judged from the previous generation's cost per job."""

QUIET = {"distributed.worker.profile.enabled": False,
         "distributed.admin.tick.interval": "500ms",
         "distributed.worker.memory.monitor-interval": "1s",
         "distributed.admin.system-monitor.interval": "2s"}
"""Dask settings of a LocalCluster that dtcc starts. By default each worker samples its
running task's stack every 10 ms and every process wakes every 20-100 ms to check on itself:
measured idle, 14 % of one core for a 2-worker cluster, against 2.4 % with these."""

# On a Dask worker: the specs the plugins delivered, and the state each thread built from one.
_SPECS: dict[str, tuple[Factory, tuple[Any, ...]]] = {}
_BUILT: dict[tuple[str, int], Callable[[Any], Any]] = {}
_LOCK = threading.Lock()


class _Evaluators(WorkerPlugin):
    """Delivers a run's factory to a worker; ``parent`` marks a LocalCluster of that pid."""

    def __init__(self, name: str, factory: Factory, args: tuple[Any, ...],
                 parent: int | None) -> None:
        self.name = name
        self.factory = factory
        self.args = args
        self.parent = parent

    def setup(self, worker: Any) -> None:
        """Keep the spec; in a LocalCluster's worker, leave Ctrl-C to the run's process."""
        if self.parent is not None and os.getppid() == self.parent:
            try:
                signal.signal(signal.SIGINT, signal.SIG_IGN)
            except ValueError:  # not the main thread of the worker process
                pass
        with _LOCK:
            _SPECS[self.name] = (self.factory, self.args)

    def teardown(self, worker: Any) -> None:
        """Forget the spec and release what every thread built from it."""
        with _LOCK:
            _SPECS.pop(self.name, None)
            built = [key for key in _BUILT if key[0] == self.name]
            states = [_BUILT.pop(key) for key in built]
        for state in states:
            close = getattr(state, "close", None)
            if callable(close):
                close()


def _mute(prefix: str) -> dict[str, int]:
    """Silence ``prefix`` and its child loggers (each has its own level); their old levels."""
    names = [prefix, *(n for n in logging.root.manager.loggerDict if n.startswith(prefix + "."))]
    levels = {name: logging.getLogger(name).level for name in names}
    for name in names:
        logging.getLogger(name).setLevel(logging.CRITICAL)
    return levels


def _restore(levels: dict[str, int]) -> None:
    for name, level in levels.items():
        logging.getLogger(name).setLevel(level)


def _state(name: str) -> Callable[[Any], Any]:
    key = (name, threading.get_ident())
    with _LOCK:
        state = _BUILT.get(key)
        spec = _SPECS.get(name)
    if state is not None:
        return state
    if spec is None:
        raise RuntimeError(f"dtcc: worker has no plugin {name} (was the run closed?)")
    factory, args = spec
    state = factory(*args)
    with _LOCK:
        _BUILT[key] = state
    return state


def _run_batch(name: str, jobs: list[Any]) -> list[Any]:
    """Run on a Dask worker: this thread's state for the run, applied to each job."""
    state = _state(name)
    return [state(job) for job in jobs]


def batch_size(jobs: int, threads: int, seconds_per_job: float | None) -> int:
    """Jobs per batch: at least ``BATCH_SECONDS`` of work, within ``BATCHES_PER_THREAD``."""
    fewest, most = BATCHES_PER_THREAD
    small = -(-jobs // (most * threads))
    large = max(1, -(-jobs // (fewest * threads)))
    if seconds_per_job is None:  # first generation: the cost is unknown, balance most
        return max(1, small)
    enough = math.ceil(BATCH_SECONDS / max(seconds_per_job, 1e-9))
    return max(1, min(large, max(small, enough)))


class DaskExecutor(BatchExecutor):
    """A run's executor on a Dask cluster (a scheduler's address, or ``"local"``)."""

    def __init__(self, scheduler: Scheduler, workers: int, factory: Factory,
                 args: tuple[Any, ...]) -> None:
        self.address = scheduler.address
        self._name = f"dtcc-{uuid.uuid4().hex}"
        self._batch = 0
        self._cost: float | None = None  # thread-seconds per job in the last generation
        self._cluster: LocalCluster | None = None
        # Dask logs a lost connection or a restarted worker as tracebacks on stderr, over the
        # progress display; the run reports what matters itself (one line), so they are muted
        # while it runs.
        self._levels = _mute("distributed")
        try:
            self._client = self._connect(scheduler.address, workers)
            self._install(_Evaluators(self._name, factory, args,
                                      os.getpid() if self._cluster is not None else None))
        except BaseException:
            self._close_cluster()
            _restore(self._levels)
            raise
        self.scheduler_address = str(self._client.scheduler_info().get("address", self.address))
        """The scheduler's own address (a LocalCluster's ``tcp://127.0.0.1:…``)."""
        if scheduler.announce is not None:
            scheduler.announce(self._describe())

    def _connect(self, address: str, workers: int) -> Client:
        if address == "local":
            with dask.config.set(QUIET):  # read as the cluster starts; workers inherit it
                self._cluster = LocalCluster(n_workers=max(workers, 1), threads_per_worker=1,
                                             processes=True, dashboard_address=":0",
                                             silence_logs=logging.CRITICAL)
                return Client(self._cluster, set_as_default=False)
        try:
            return Client(address, timeout="10s", set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise DtccError(address, f"cannot reach the Dask scheduler ({exc})") from None

    def _install(self, plugin: _Evaluators) -> None:
        try:
            self._client.register_plugin(plugin, name=self._name)
        except (ImportError, AttributeError, TypeError, ValueError, RuntimeError) as exc:
            self._client.close()
            raise DtccError(self.address, f"a Dask worker cannot hold dtcc's evaluator ({exc}); "
                            "every worker needs the same dtcc and Python installed") from None

    def _describe(self) -> str:
        info = self._client.scheduler_info()
        where = "LocalCluster" if self._cluster is not None else "Dask scheduler"
        board = (f"dashboard {self._client.dashboard_link}"
                 if "dashboard" in info.get("services", {}) else "no dashboard")
        return (f"{where} {info.get('address', self.address)}: {len(info.get('workers', {}))} "
                f"workers, {self._threads()} threads; {board}")

    def _threads(self) -> int:
        return sum(self._client.nthreads().values())

    def map_ordered(self, jobs: list[Any], on_result: Callable[[int], None] | None) -> list[Any]:
        """Send the jobs in batches, gather them in order; one error if the scheduler goes."""
        self._batch += 1
        results: list[Any] = []
        started = time.monotonic()
        try:
            threads = max(self._threads(), 1)
            size = batch_size(len(jobs), threads, self._cost)
            futures = [self._client.submit(_run_batch, self._name, jobs[i:i + size],
                                           key=f"{self._name}-{self._batch}-{i}", pure=False)
                       for i in range(0, len(jobs), size)]
            for future in futures:
                done = self._result(future)
                results.extend(done)
                if on_result is not None:
                    on_result(len(done))
        except (CancelledError, OSError) as exc:
            if not self._gone():
                raise  # a job's own error, or a cancelled batch: not the scheduler's
            raise self._lost() from exc
        if jobs:
            self._cost = (time.monotonic() - started) * threads / len(jobs)
        return results

    def _result(self, future: DaskFuture[list[Any]]) -> list[Any]:
        # Waiting here rather than in ``future.result()`` notices a lost scheduler at once:
        # the client would otherwise try to reconnect for its whole timeout first.
        ready = threading.Event()
        future.add_done_callback(lambda _: ready.set())
        while not ready.wait(0.25):
            if self._client.status != "running":
                raise self._lost()
        return future.result()

    def _gone(self, patience: float = 2.0) -> bool:
        """Whether the scheduler connection is lost; a call may fail before the client knows."""
        deadline = time.monotonic() + patience
        while self._client.status == "running" and time.monotonic() < deadline:
            time.sleep(0.05)
        return self._client.status != "running"

    def _lost(self) -> DtccError:
        return DtccError(self.address, "lost the Dask scheduler in the middle of a generation; "
                         "the run directory keeps the last finished generation's checkpoint: "
                         "continue with --resume (with the scheduler back, or without "
                         "--scheduler)")

    def submit(self, fn: Callable[..., T], /, *args: Any, **kwargs: Any) -> Future[T]:
        """Run ``fn(*args, **kwargs)`` on some worker (no run state); a plain future."""
        remote: DaskFuture[T] = self._client.submit(fn, *args, pure=False, **kwargs)
        future: Future[T] = Future()

        def settle(done: DaskFuture[T]) -> None:
            try:
                future.set_result(done.result())
            except BaseException as exc:  # the caller sees it from future.result()
                future.set_exception(exc)

        remote.add_done_callback(settle)
        return future

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Release the workers' state, disconnect, and close a cluster this run started."""
        try:
            if self._client.status == "running":
                self._client.unregister_worker_plugin(self._name)
        except Exception:  # noqa: BLE001 - a lost scheduler has nothing left to release
            pass
        finally:
            try:
                self._client.close(timeout=5)
            except Exception:  # noqa: BLE001
                pass
            self._close_cluster()
            _restore(self._levels)

    def _close_cluster(self) -> None:
        if self._cluster is not None:
            cluster, self._cluster = self._cluster, None
            cluster.close(timeout=10)
