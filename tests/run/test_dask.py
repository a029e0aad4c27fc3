"""Runs on a real Dask cluster end identical to serial runs, also when a worker is killed.

One ``LocalCluster`` of two single-threaded worker processes serves the module, reached by
its ``tcp://`` address as a remote scheduler is; ``--scheduler local`` (which starts its own)
is in ``test_dask_faults.py``. Every run kind — discrete, co-evolution, tabular — is
compared with the same seed run in this process.
"""

from __future__ import annotations

import json
import os
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from distributed import Client

from dtcc.cli import main
from dtcc.config import RunConfig, load
from dtcc.kinds.episodic import FitnessWorker, Job
from dtcc.kinds.registry import evolve
from dtcc.kinds.tabular import evolve_tabular
from dtcc.kinds.workspace import grammar_for, task_for
from dtcc.run import Reporter, RunDir, SerialExecutor, map_jobs
from dtcc.run.dask_executor import DaskExecutor
from dtcc.run.scheduler import Scheduler, use_scheduler
from tests.kinds.continuous.test_loop import _config as coevo_config
from tests.kinds.tabular.test_run import config as breast_cancer
from tests.run.test_dask_faults import _alive, _descendants
from tests.runs import final_state, tiny_cartpole

pytestmark = pytest.mark.e2e


def _serial_config(tmp_path: Path) -> RunConfig:
    return load(tiny_cartpole(tmp_path / "jobs.toml", tmp_path / "jobs", n_p=4))


@pytest.fixture(scope="module")
def local(tmp_path_factory: pytest.TempPathFactory) -> Iterator[DaskExecutor]:
    """dtcc's own ``--scheduler local`` cluster; closing it must end its worker processes."""
    before = _descendants(os.getpid())
    config = _serial_config(tmp_path_factory.mktemp("local"))
    executor = DaskExecutor(Scheduler("local"), 2, FitnessWorker, (config,))
    workers = _descendants(os.getpid()) - before
    with executor:
        yield executor
    assert len(workers) >= 2 and not [pid for pid in workers if _alive(pid)]


@pytest.fixture(scope="module")
def cluster(local: DaskExecutor) -> Iterator[Client]:
    """A client of that cluster, reached by its tcp:// address as a remote one is."""
    with Client(local.scheduler_address, set_as_default=False) as client:
        yield client


def test_jobs_come_back_in_order(tmp_path: Path, local: DaskExecutor) -> None:
    config = _serial_config(tmp_path)
    root = np.random.SeedSequence(3)
    grammar = grammar_for(config, task_for(config))
    texts = [m.phenotype if (m := grammar.map(grammar.sample_genotype(np.random.default_rng(i))))
             else None for i in range(40)]
    jobs = [Job(text, seed) for text, seed in zip(texts, root.spawn(40), strict=True)]
    told: list[int] = []
    with SerialExecutor(FitnessWorker, (config,)) as serial:
        expected = map_jobs(serial, jobs)
    assert map_jobs(local, jobs, on_result=told.append) == expected
    assert sum(told) == 40 and len(told) > 2  # in batches, reported as they arrive


def _evolve(config: Path, scheduler: str | None, reporter: Reporter | None = None) -> Path:
    cfg = load(config)
    with use_scheduler(Scheduler(scheduler) if scheduler else None):
        outcome = evolve(cfg, RunDir(cfg.run.out), reporter=reporter)
    assert outcome.finished
    return Path(cfg.run.out)


def _policy(run: Path) -> dict[str, Any]:
    data = json.loads((run / "best.policy.json").read_text())
    return {"tree": data["tree"], "metrics": data["metrics"], "leaves": data["leaves"]}


def test_coevolution_on_dask_is_the_serial_run(tmp_path: Path, cluster: Client) -> None:
    serial = _evolve(coevo_config(tmp_path, n_p=6, generations=1, out="serial"), None)
    dask = _evolve(coevo_config(tmp_path, n_p=6, generations=1, out="dask"),
                   cluster.scheduler.address)
    assert final_state(serial) == final_state(dask)  # the best individual included


def test_tabular_on_dask_is_the_serial_run(tmp_path: Path, cluster: Client) -> None:
    small = breast_cancer(n_p=8, generations=1)
    evolve_tabular(small, tmp_path / "serial")
    with use_scheduler(Scheduler(cluster.scheduler.address)):
        evolve_tabular(small, tmp_path / "dask", workers=2)
    assert final_state(tmp_path / "serial") == final_state(tmp_path / "dask")
    assert _policy(tmp_path / "serial") == _policy(tmp_path / "dask")


class _KillOneWorker(Reporter):
    """SIGKILLs a worker process that is running a batch, once, from generation 1 on."""

    def __init__(self, client: Client) -> None:
        self.client, self.generations = client, 0
        self.killed: tuple[str, int, list[str]] | None = None

    def evaluated(self, count: int) -> None:
        if self.killed is not None or self.generations < 1:
            return
        busy = {w: list(keys) for w, keys in self.client.processing().items() if keys}
        if busy:
            address, keys = next(iter(busy.items()))
            pid = self.client.run(os.getpid, workers=[address])[address]
            os.kill(pid, signal.SIGKILL)
            self.killed = (address, pid, keys)

    def generation(self, row: dict[str, Any], summary: str) -> None:
        self.generations += 1


def _slow_cartpole(path: Path, out: Path) -> Path:
    """Jobs long enough (gymnasium, 20 episodes) that a worker is busy when results come."""
    config = tiny_cartpole(path, out, n_p=24, generations=4)
    text = config.read_text().replace("[fitness]\nepisodes = 2\n",
                                      '[fitness]\nepisodes = 20\nbackend = "gymnasium"\n')
    assert "backend" in text
    config.write_text(text)
    return config


def test_a_worker_killed_mid_generation_changes_nothing(tmp_path: Path, cluster: Client) -> None:
    serial = _evolve(_slow_cartpole(tmp_path / "c.toml", tmp_path / "serial"), None)
    killer = _KillOneWorker(cluster)
    killed = _evolve(_slow_cartpole(tmp_path / "k.toml", tmp_path / "killed"),
                     cluster.scheduler.address, killer)
    assert killer.killed is not None, "no worker was busy when the generation's results came"
    address, pid, keys = killer.killed
    assert keys and all(str(key).startswith("dtcc-") for key in keys)
    assert not _alive(pid)  # the worker process really died (its nanny started another)
    assert final_state(serial) == final_state(killed)


def test_run_scheduler_is_checked_like_every_key(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    config = tiny_cartpole(tmp_path / "c.toml", tmp_path / "run")
    config.write_text(config.read_text() + 'scheduler = "8786"\n')
    assert main(["evolve", str(config), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "run.scheduler" in err and "tcp://HOST:8786" in err and len(err.splitlines()) == 1
    assert main(["evolve", str(tiny_cartpole(tmp_path / "d.toml", tmp_path / "run")),
                 "--scheduler", "nowhere", "--quiet"]) == 2
    assert "run.scheduler" in capsys.readouterr().err


def _search(config: Path, out: Path, scheduler: str | None,
            reporter: Reporter | None = None) -> Path:
    """Any kind's generations through the registry, as ``dtcc evolve`` runs them."""
    from dtcc.kinds.registry import RunRequest, kind_for_config

    _, run = kind_for_config(RunRequest(config, out=str(out)))
    with use_scheduler(Scheduler(scheduler) if scheduler else None):
        outcome = run.search(RunDir(out), resume=False, force=False,
                             reporter=reporter or Reporter())
    assert outcome.finished
    return out


def _slow_team(folder: Path) -> Path:
    """Team jobs long enough (60-step episodes) that a worker is busy when results come."""
    from tests.kinds.test_behaviours import TEAM

    text = TEAM.format(generations=2, out=folder / "unused").replace(
        "max_cycles = 12", "max_cycles = 60").replace("n_p = 4", "n_p = 8")
    path = folder / "team.toml"
    path.write_text(text)
    return path


def _slow_vision(folder: Path) -> Path:
    """Pipeline jobs of 200 emulator steps each."""
    from tests.kinds.vision.test_cli import CONFIG

    text = CONFIG.format(out=folder / "unused").replace("generations = 0", "generations = 2")
    text = text.replace("population = 3", "population = 6").replace(
        "vision_samples = 5", "vision_samples = 40").replace("tree_samples = 10",
                                                            "tree_samples = 40")
    path = folder / "vision.toml"
    path.write_text(text.replace("max_steps = 40", "max_steps = 300", 1))
    return path


@pytest.mark.parametrize("make", [_slow_team, _slow_vision], ids=["team", "vision"])
def test_a_worker_killed_mid_generation_changes_nothing_for_teams_and_pipelines(
        tmp_path: Path, cluster: Client, make: Any) -> None:
    config = make(tmp_path)
    serial = _search(config, tmp_path / "serial", None)
    killer = _KillOneWorker(cluster)
    killed = _search(config, tmp_path / "killed", cluster.scheduler.address, killer)
    assert killer.killed is not None, "no worker was busy when the generation's results came"
    assert not _alive(killer.killed[1])
    assert final_state(serial) == final_state(killed)
