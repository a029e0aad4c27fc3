"""``dtcc evolve``: run a search from a TOML config, or from a grammar and an env id."""

from __future__ import annotations

import shlex
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.table import Table

from dtcc.commands.simplify import removals, report
from dtcc.config import GrammarConfig, RunConfig, TaskConfig, task_kind
from dtcc.config import load as load_config
from dtcc.errors import ConfigError
from dtcc.evolve import evolve
from dtcc.finish import finish
from dtcc.ir import to_text
from dtcc.run import RunDir
from dtcc.run.progress import ConsoleReporter
from dtcc.run.scheduler import Scheduler, use_scheduler
from dtcc.workspace import grammar_for, task_for

__all__ = ["register", "resolve_config"]


def resolve_config(config: Path | None, grammar: str | None, env: str | None,
                   overrides: dict[str, Any]) -> RunConfig:
    """The config file (or defaults for --grammar/--env) with command-line overrides."""
    if config is None and (grammar is None or env is None):
        raise ConfigError("dtcc evolve", "give a CONFIG.toml, or both --grammar and --env")
    base = load_config(config) if config is not None else RunConfig(base_dir=str(Path.cwd()))
    if grammar is not None:
        base = replace(base, grammar=GrammarConfig(grammar, base.grammar.max_wraps),
                       base_dir=str(Path.cwd()) if config is None else base.base_dir)
    if env is not None:
        base = replace(base, task=TaskConfig(env, base.task.features))
    run = {k: v for k, v in overrides.items() if v is not None and k != "population"}
    if run:
        base = replace(base, run=replace(base.run, **run))
    if overrides.get("population") is not None:
        base = replace(base, ge=replace(base.ge, n_p=overrides["population"]))
    if config is None and "out" not in run:
        stem = Path(grammar or "run").stem
        base = replace(base, run=replace(base.run, out=f"runs/{stem}-s{base.run.seed}"))
    return base


def _scheduler(address: str | None, console: Console) -> Scheduler | None:
    """Where evaluations go (None: here); the address is checked as ``[run] scheduler`` is."""
    if address is None:
        return None
    replace(RunConfig().run, scheduler=address)  # one error line if it is not an address
    return Scheduler(address, announce=lambda line: console.print(line, highlight=False,
                                                                  soft_wrap=True))


def _summary(console: Console, run_dir: RunDir, finished: Any) -> None:
    m = finished.policy.metrics
    table = Table(title="best policy", show_header=False)
    for key in ("train_mean", "test_mean", "test_std", "solved_share", "complexity_M",
                "splits", "depth"):
        value = m.get(key)
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    console.print(table)
    tree = finished.simplified.policy.program.tree
    names = [spec.name for spec in finished.simplified.policy.program.inputs]
    console.print(f"simplified rules: {to_text(tree, names=names)}", soft_wrap=True)
    console.print(report(finished.simplified))
    console.print(removals(finished.simplified), soft_wrap=True)
    figures = "fitness.png actions.png" if run_dir.actions_plot.exists() else "fitness.png"
    console.print(f"wrote {run_dir.path}/: config.toml log.csv checkpoint.json {figures} "
                  "best.policy.json simplified.policy.json "
                  + " ".join(p.name for p in finished.outputs), soft_wrap=True)


def _evolve(
    config: Path | None = typer.Argument(None, help="Experiment TOML (see examples/)."),
    grammar: str | None = typer.Option(None, "--grammar", help="BNF grammar file."),
    env: str | None = typer.Option(None, "--env", help="Gymnasium id, e.g. CartPole-v1."),
    out: str | None = typer.Option(None, "--out", help="Run directory."),
    seed: int | None = typer.Option(None, "--seed", help="Root seed."),
    workers: int | None = typer.Option(None, "--workers", help="Worker processes."),
    generations: int | None = typer.Option(None, "--generations", help="n_g."),
    population: int | None = typer.Option(None, "--population", help="n_p."),
    resume: bool = typer.Option(False, "--resume", help="Continue the run in --out."),
    force: bool = typer.Option(False, "--force", help="Start over in --out even if it holds "
                               "a run or other files (files of the same names are replaced)."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress display."),
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Evaluate on Dask: tcp://HOST:PORT of a scheduler, or "
        "'local' for a LocalCluster of --workers processes (default: [run] scheduler)."),
) -> None:
    """Evolve a decision-tree policy (GE + Q-learning leaves; continuous: + UMDA_c actions).

    A config with ``[task] kind = "tabular"`` evolves a classifier on a CSV table instead.
    """
    command = "dtcc " + shlex.join(sys.argv[1:])
    kind = task_kind(config) if config is not None else None  # the other kinds load lazily
    if config is not None and kind == "vision":
        if grammar is not None or env is not None or population is not None \
                or scheduler is not None:
            raise ConfigError("dtcc evolve", "--grammar, --env, --population and --scheduler "
                              "do not apply to vision configs (set them in the TOML)")
        from dtcc.vision.cli import evolve_command as evolve_vision

        evolve_vision(config, {"out": out, "seed": seed, "workers": workers,
                               "generations": generations}, resume=resume, force=force,
                      command=command, quiet=quiet)
        return
    if config is not None and _team(kind, grammar, env, population):
        from dtcc.marl.cli import evolve_command as evolve_team

        evolve_team(config, out, resume=resume, force=force, workers=workers, seed=seed,
                    generations=generations, command=command, console=Console(quiet=quiet))
        return
    if config is not None and kind == "tabular":
        if grammar is not None or env is not None or population is not None:
            raise ConfigError("dtcc evolve", "--grammar, --env and --population do not apply "
                              "to tabular configs (set them in the TOML)")
        from dtcc.tabular.cli import evolve_command

        with use_scheduler(_scheduler(scheduler, Console(stderr=True, quiet=quiet))):
            evolve_command(config, out, resume=resume, force=force, workers=workers,
                           seed=seed, generations=generations, command=command,
                           console=Console(quiet=quiet))
        return
    cfg = resolve_config(config, grammar, env, {"out": out, "seed": seed, "workers": workers,
                                                "generations": generations,
                                                "population": population})
    console = Console(stderr=True, quiet=quiet)
    where = _scheduler(scheduler or cfg.run.scheduler, console)
    cfg = replace(cfg, run=replace(cfg.run, scheduler=None))  # not part of the run's identity
    task = task_for(cfg)
    grammar_obj = grammar_for(cfg, task)
    with RunDir(cfg.run.out) as run_dir, use_scheduler(where):  # locked until outputs exist
        outcome = evolve(cfg, run_dir, resume=resume, force=force,
                         reporter=ConsoleReporter(console), grammar=grammar_obj)
        if not outcome.finished:
            last = outcome.rows[-1]["generation"] if outcome.rows else "—"
            Console(stderr=True).print(
                f"stopped after generation {last} (checkpoint written); continue with: "
                f"dtcc evolve ... --out {run_dir.path} --resume")
            raise typer.Exit(130)
        if outcome.best is None:
            raise ConfigError(str(run_dir.path), "no valid individual was found; the genotype "
                              "may be too short for the grammar")
        finished = finish(cfg, run_dir, task, grammar_obj, outcome.best, outcome.rows, command)
    _summary(Console(quiet=quiet), run_dir, finished)


def _team(kind: str | None, grammar: str | None, env: str | None, population: int | None
          ) -> bool:
    """Whether the config's ``kind`` is a team run (``[task] kind = "team"``, chapter 6).

    Read with ``task_kind`` rather than ``dtcc.marl``, whose import brings numba's feature
    kernel: a gymnasium run should not pay for it (nor for the vision or tabular modules).
    """
    if kind != "team":
        return False
    if grammar is not None or env is not None or population is not None:
        raise ConfigError("dtcc evolve", "--grammar, --env and --population do not apply "
                          "to team configs (set them in the TOML)")
    return True


def register(app: typer.Typer) -> None:
    """Add ``evolve`` to the CLI."""
    app.command("evolve")(_evolve)
