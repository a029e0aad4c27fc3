"""The run directory and the things a run resolves before it starts (task, grammar).

Layout of a run directory::

    config.toml        the resolved configuration, every default written out
    log.csv            one row per generation (rewritten atomically with each checkpoint)
    checkpoint.json    GE state (and UMDA state for co-evolution), best individual and log,
                       written atomically per generation
    best.policy.json   the best tree with learned leaves, test metrics and provenance
    fitness.png        best and mean fitness per generation
    actions.png        continuous tasks: the co-evolved action values per generation
    simplified.policy.json, policy.py, policy.h, policy.c, policy.md
                       the simplified best policy and what it compiles to

Nothing in an existing run is overwritten unless the user asked to resume it.
"""

from __future__ import annotations

import csv
import io
import json
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from dtcc.artifacts import ensure_writable_dir, write_json, write_text
from dtcc.config import RunConfig, dump_toml
from dtcc.errors import DtccError
from dtcc.grammar import Grammar, load
from dtcc.ir import parse
from dtcc.resources import grammar_path
from dtcc.tasks import TaskSpec, get_task

if TYPE_CHECKING:
    from dtcc.evolve import Best, LogRow

__all__ = ["CHECKPOINT_FORMAT", "Checkpoint", "RunDir", "grammar_for", "resolve_grammar",
           "task_for"]

CHECKPOINT_FORMAT = "dtcc.checkpoint/1"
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
        except DtccError as exc:
            raise DtccError(f"grammar {path}", f"does not fit {task.id}: {exc}") from exc


@dataclass(frozen=True)
class Checkpoint:
    """Everything needed to continue a run exactly."""

    ge: dict[str, Any]
    best: Best | None
    rows: tuple[LogRow, ...]
    umda: dict[str, Any] | None = None
    """The action-set search of a co-evolution run (``UMDA.state()``); None if discrete."""


def _fingerprint(config: RunConfig) -> str:
    """The configuration minus what may change on resume (workers, generations, out)."""
    run = replace(config.run, workers=1, generations=0, out="")
    return dump_toml(replace(config, run=run))


class RunDir:
    """A run directory: creation, checkpoints, and refusal to clobber an existing run."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.config = self.path / "config.toml"
        self.log = self.path / "log.csv"
        self.checkpoint = self.path / "checkpoint.json"
        self.policy = self.path / "best.policy.json"
        self.plot = self.path / "fitness.png"
        self.actions_plot = self.path / "actions.png"
        self.simplified = self.path / "simplified.policy.json"
        self.stamp = ""
        """Fingerprint of the configuration this run's checkpoints carry."""

    def start(self, config: RunConfig) -> None:
        """Create the directory for a new run; refuse one that already holds a run."""
        if self.checkpoint.exists():
            raise DtccError(str(self.path), "already holds a run; pass --resume to continue "
                            "it or choose another --out")
        ensure_writable_dir(self.path)
        self.stamp = _fingerprint(config)
        write_text(self.config, dump_toml(config))

    def write_checkpoint(self, checkpoint: Checkpoint, row: LogRow) -> None:
        """Persist the state after a generation: checkpoint first, then the log it implies."""
        data: dict[str, Any] = {
            "format": CHECKPOINT_FORMAT,
            "config": self.stamp,
            "ge": checkpoint.ge,
            "best": None if checkpoint.best is None else checkpoint.best.to_json(),
            "log": [r.as_list() for r in checkpoint.rows],
        }
        if checkpoint.umda is not None:
            data["umda"] = checkpoint.umda
        write_json(self.checkpoint, data, indent=None)
        write_text(self.log, _csv(checkpoint.rows))

    def read_checkpoint(self, config: RunConfig) -> Checkpoint:
        """The checkpoint to resume from; every problem is one clear error."""
        self.stamp = _fingerprint(config)
        where = str(self.checkpoint)
        try:
            data = json.loads(self.checkpoint.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise DtccError(where, "no checkpoint to resume (start the run without --resume)"
                            ) from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise DtccError(where, f"corrupted checkpoint ({exc})") from None
        return _read_checkpoint(data, self.stamp, where)


def _read_checkpoint(data: Any, fingerprint: str, where: str) -> Checkpoint:
    from dtcc.evolve import LOG_COLUMNS, Best, LogRow

    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        raise DtccError(where, f"not a {CHECKPOINT_FORMAT} checkpoint")
    if data.get("config") != fingerprint:
        raise DtccError(where, "was written by a different configuration; resume with the "
                        "run's own config.toml")
    try:
        rows = tuple(LogRow(int(r[0]), float(r[1]), float(r[2]), float(r[3]), float(r[4]),
                            int(r[5]), int(r[6]), float(r[7])) for r in data["log"])
        if any(len(r) != len(LOG_COLUMNS) for r in data["log"]):
            raise ValueError("log row of the wrong length")
        best = None if data["best"] is None else Best.from_json(data["best"])
        ge, umda = data["ge"], data.get("umda")
        if not isinstance(ge, dict):
            raise ValueError("ge state is not an object")
        if umda is not None and not isinstance(umda, dict):
            raise ValueError("umda state is not an object")
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise DtccError(where, f"corrupted checkpoint ({exc})") from None
    return Checkpoint(ge, best, rows, umda)


def _csv(rows: tuple[LogRow, ...]) -> str:
    from dtcc.evolve import LOG_COLUMNS

    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(LOG_COLUMNS)
    for row in rows:
        writer.writerow(row.as_list())
    return out.getvalue()
