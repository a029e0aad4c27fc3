"""What a gymnasium run resolves before it starts: its task and its grammar, proven to fit.

The run directory itself is ``dtcc.run.RunDir``, shared by every run kind.
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from dtcc.config import GrammarConfig, RunConfig, TaskConfig
from dtcc.config import load as load_config
from dtcc.errors import ConfigError, DtccError
from dtcc.grammar import Grammar, load
from dtcc.ir import parse
from dtcc.ir.limits import DepthError
from dtcc.resources import grammar_path
from dtcc.tasks import TaskSpec, get_task

__all__ = ["check_fit", "grammar_for", "resolve_config", "resolve_grammar", "task_for"]

_INPUT_REF = re.compile(r"x\s*\[\s*(\d+)\s*\]")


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


def task_for(config: RunConfig) -> TaskSpec:
    """The task the configuration names (a clear error for unknown ids)."""
    return get_task(config.task.env)


def resolve_grammar(path: str, base_dir: str = ".") -> Path:
    """A grammar path relative to ``base_dir``, else the shipped grammar of that name."""
    candidate = Path(base_dir) / path
    if candidate.is_file():
        return candidate
    if Path(path).is_file():
        return Path(path)
    shipped = grammar_path(Path(path).name)
    if shipped.is_file():
        return shipped
    raise DtccError(f"grammar {path}", f"no such file (looked in {base_dir} and the shipped "
                    "grammars; `dtcc grammar list` names those)")


def grammar_for(config: RunConfig, task: TaskSpec) -> Grammar:
    """Load the run's grammar bound to the task and prove the two fit together."""
    path = resolve_grammar(config.grammar.path, config.base_dir)
    bindings = {"n_inputs": task.n_inputs, "n_actions": task.n_actions}
    grammar = load(path, bindings=bindings)
    check_fit(grammar, path, task)
    return grammar


def check_fit(grammar: Grammar, path: Path, task: TaskSpec, samples: int = 64) -> None:
    """Refuse a grammar that names inputs the task lacks or yields trees the task rejects."""
    text = path.read_text(encoding="utf-8")
    used = sorted({int(m) for m in _INPUT_REF.findall(text)})
    if used and used[-1] >= task.n_inputs:
        raise DtccError(f"grammar {path}", f"names input x[{used[-1]}] but {task.id} has "
                        f"{task.n_inputs} inputs (x[0]..x[{task.n_inputs - 1}])")
    rng = np.random.default_rng(0)
    for _ in range(samples):
        phenotype = grammar.sample(rng)
        try:
            parse(phenotype, task.signature)
        except DepthError:  # fits, but too deep: the search scores such trees invalid
            continue
        except DtccError as exc:
            raise DtccError(f"grammar {path}", f"does not fit {task.id}: {exc}") from exc
