"""What a gymnasium run resolves before it starts: its task and its grammar, proven to fit.

The run directory itself is ``dtcc.run.RunDir``, shared by every run kind.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from dtcc.config import RunConfig
from dtcc.errors import DtccError
from dtcc.grammar import Grammar, load
from dtcc.ir import parse
from dtcc.ir.limits import DepthError
from dtcc.resources import grammar_path
from dtcc.tasks import TaskSpec, get_task

__all__ = ["check_fit", "grammar_for", "resolve_grammar", "task_for"]

_INPUT_REF = re.compile(r"x\s*\[\s*(\d+)\s*\]")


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
