"""The run framework: every run kind is a composition of four seams.

* **Search** — ask/tell with a plain-JSON state (``dtcc.ge.GrammaticalEvolution``,
  ``dtcc.kinds.continuous.UMDA``, the tabular population); randomness comes in from the caller.
* **Evaluator** — a picklable job → result, heavy state built once per worker process.
* **Executor** — ``make_executor`` / ``map_jobs``: this process, local worker processes, or
  a Dask cluster inside ``use_scheduler(Scheduler(address))``.
* **RunDir** — lock, config, checkpoint, log, resume and outputs, one implementation.

``drive`` is the one generational loop; a run kind hands it a ``Generations`` object.
"""

from dtcc.run.executor import Scheduler, SerialExecutor, make_executor, map_jobs, use_scheduler
from dtcc.run.loop import Generations, Reporter, RunOutcome, StopFlag, drive
from dtcc.run.rundir import CHECKPOINT_FORMAT, LogRows, RunDir, Saved
from dtcc.run.search import Search

__all__ = ["CHECKPOINT_FORMAT", "Generations", "LogRows", "Reporter", "RunDir", "RunOutcome",
           "Saved", "Scheduler", "Search", "SerialExecutor", "StopFlag", "drive", "make_executor",
           "map_jobs", "use_scheduler"]
