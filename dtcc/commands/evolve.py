"""``dtcc evolve``: run a search from a TOML config, or from a grammar and an env id.

One driver for every run kind (found in ``dtcc.kinds.registry``): the same overrides, the
same ``--scheduler``, and the same ending. A run stopped by Ctrl-C keeps its checkpoint,
writes nothing that looks finished, prints the command that resumes it and exits 130.
"""

from __future__ import annotations

import shlex
import sys
from dataclasses import replace
from pathlib import Path

import typer
from rich.console import Console

from dtcc.config import RunConfig
from dtcc.errors import ConfigError
from dtcc.kinds.registry import RunRequest, kind_for_config
from dtcc.provenance import portable_command
from dtcc.run import RunDir
from dtcc.run.progress import ConsoleReporter
from dtcc.run.scheduler import Scheduler, probe, use_scheduler
from dtcc.tasks.imports import allow_imports

__all__ = ["INTERRUPTED", "register", "resume_command", "run_request"]

INTERRUPTED = 130
"""Exit status of a run stopped by Ctrl-C (the shell's 128 + SIGINT)."""


def _scheduler(address: str | None, console: Console) -> Scheduler | None:
    """Where evaluations go (None: here); the address is checked as ``[run] scheduler`` is."""
    if address is None:
        return None
    replace(RunConfig().run, scheduler=address)  # one error line if it is not an address
    probe(address)
    return Scheduler(address, announce=lambda line: console.print(line, highlight=False,
                                                                  soft_wrap=True))


def resume_command(argv: list[str], out: Path) -> str:
    """The command line that continues a stopped run: the same one, resuming in ``out``."""
    args, skip = [], False
    for arg in argv:
        if skip:
            skip = False
            continue
        if arg in ("--force", "--resume"):
            continue
        if arg == "--out":
            skip = True
            continue
        if arg.startswith("--out="):
            continue
        args.append(arg)
    return "dtcc " + shlex.join([*args, "--out", str(out), "--resume"])


def run_request(request: RunRequest) -> None:
    """Configure, run and finish the kind ``request`` names (exit 130 when interrupted)."""
    kind, configured = kind_for_config(request)
    progress = Console(stderr=True, quiet=request.quiet)
    where = _scheduler(request.scheduler or configured.scheduler, progress)
    with RunDir(configured.run.out) as run_dir, use_scheduler(where):  # locked until the end
        outcome = configured.search(run_dir, resume=request.resume, force=request.force,
                                    reporter=ConsoleReporter(progress))
        if not outcome.finished:
            last = outcome.rows[-1]["generation"] if outcome.rows else "—"
            Console(stderr=True).print(
                f"stopped after generation {last} (checkpoint written; no final outputs); "
                f"continue with: {resume_command(sys.argv[1:], run_dir.path)}",
                highlight=False, soft_wrap=True)
            raise typer.Exit(INTERRUPTED)
        configured.finish(outcome, request.command, Console(quiet=request.quiet))


def _evolve(
    config: Path | None = typer.Argument(None, help="Experiment TOML (see examples/)."),
    grammar: str | None = typer.Option(None, "--grammar", help="BNF grammar file."),
    env: str | None = typer.Option(None, "--env", help="Gymnasium id, e.g. CartPole-v1."),
    out: str | None = typer.Option(None, "--out", help="Run directory."),
    seed: int | None = typer.Option(None, "--seed", help="Root seed."),
    workers: int | None = typer.Option(None, "--workers", help="Worker processes."),
    generations: int | None = typer.Option(None, "--generations", help="Generations after "
                                           "the initial population (n_g)."),
    population: int | None = typer.Option(None, "--population", help="n_p."),
    resume: bool = typer.Option(False, "--resume", help="Continue the run in --out."),
    force: bool = typer.Option(False, "--force", help="Start over in --out even if it holds "
                               "a run or other files (files of the same names are replaced)."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress display."),
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Evaluate on Dask: tcp://HOST:PORT of a scheduler, or "
        "'local' for a LocalCluster of --workers processes (default: [run] scheduler)."),
    allow_import: list[str] = typer.Option([], "--allow-import", metavar="MODULE", help=
        "Let [task] env = 'MODULE:...' import MODULE and run its code (repeatable); without "
        "it only registered environment ids are taken."),
) -> None:
    """Evolve a policy: a decision tree (GE + Q-learning leaves), a team or a pipeline.

    The config's [task] kind picks the run kind (tabular, team, vision); without one it is
    a gymnasium run, with co-evolved action sets when the task's actions are continuous.
    With --resume and --out but no CONFIG, the run continues from DIR/config.toml.
    """
    allow_imports(allow_import)
    if config is None and resume and out is not None and grammar is None and env is None:
        config = _recorded_config(Path(out))
    run_request(RunRequest(config, out, seed, workers, generations, resume, force, quiet,
                           scheduler, portable_command(sys.argv[1:]), grammar, env,
                           population))


def _recorded_config(out: Path) -> Path:
    """The configuration a run directory recorded (what ``--resume --out DIR`` continues)."""
    recorded = out / "config.toml"
    if not recorded.is_file():
        raise ConfigError(str(out), "holds no config.toml to resume from; give the CONFIG "
                          "the run was started with")
    return recorded


def register(app: typer.Typer) -> None:
    """Add ``evolve`` to the CLI."""
    app.command("evolve")(_evolve)
