"""``evolve_tabular``: a whole supervised run, from a TOML config to compiled classifiers.

Data flow: CSV → folds (seeded; the test fold split off) → GE genotypes → grammar mapping →
phenotype → typed IR → vectorised scores on the training folds → worst-fold or mean
aggregation → best-wise + parent replacement (one objective) or NSGA-II (several) → after
the last generation: the Pareto front as policies, the best by a named objective, its test
scores, ``pareto.png``, leaf histograms and the compiled Python, C and rule sheet.

Layout of a run directory::

    config.toml         the resolved configuration (data path absolute)
    grammar.bnf         the grammar that ran (generated from Table 7.3 unless given)
    log.csv             one row per generation, rewritten with each checkpoint
    checkpoint.json     population, scores and log after every generation (atomic)
    best.policy.json    the front's best tree by ``fitness.select``, as evolved
    simplified.policy.json  the same decisions after the proven passes; compiled below
    front/front_NN.policy.json  every distinct tree of the final Pareto front
    metrics.json        fold, training and test scores of the best tree and the front
    pareto.png, leaves.png, policy.py, policy.h, policy.c, policy.md

Determinism: the folds come from ``SeedSequence(seed, spawn_key=(3,))`` and generation
``g`` breeds from ``(0, g)``; evaluation draws nothing, so the result is the same for any
number of workers and across an interrupted and resumed run.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dtcc.artifacts import ensure_writable_dir, write_json, write_text
from dtcc.errors import DtccError
from dtcc.grammar import Grammar, load
from dtcc.parallel import make_executor, map_jobs
from dtcc.policy import Policy
from dtcc.tabular.config import TabularConfig, dump_toml, from_dict, load_tabular_config
from dtcc.tabular.grammar import table_grammar
from dtcc.tabular.problem import Evaluator, Prepared, prepare
from dtcc.tabular.scoring import INVALID
from dtcc.tabular.search import Population, breed, initial, merge
from dtcc.workspace import resolve_grammar

__all__ = ["CHECKPOINT_FORMAT", "TabularOutcome", "evolve_tabular", "resolve_config"]

CHECKPOINT_FORMAT = "dtcc.tabular.checkpoint/1"
Floats = NDArray[np.float64]
Ints = NDArray[np.int64]


@dataclass
class TabularOutcome:
    """What a run produced: its directory, best policy, front and scores."""

    run_dir: Path
    best: Policy | None
    front: list[Policy] = field(default_factory=list)
    metrics: dict[str, Any] = field(default_factory=dict)
    log: list[dict[str, float]] = field(default_factory=list)


def resolve_config(config: TabularConfig | Mapping[str, Any] | str | Path,
                   seed: int | None = None, workers: int | None = None,
                   generations: int | None = None) -> TabularConfig:
    """A config from a file, parsed TOML data or an object, with command-line overrides."""
    if isinstance(config, str | Path):
        resolved = load_tabular_config(config)
    elif isinstance(config, TabularConfig):
        resolved = config
    else:
        resolved = from_dict(dict(config))
    run = resolved.run
    run = dataclasses.replace(run, seed=run.seed if seed is None else seed,
                              workers=run.workers if workers is None else workers)
    search = resolved.search
    if generations is not None:
        search = dataclasses.replace(search, generations=generations)
    return dataclasses.replace(resolved, run=run, search=search)


def _grammar(config: TabularConfig, prepared: Prepared, run_dir: Path) -> Grammar:
    """Write the run's grammar file and load it bound to the table."""
    task = prepared.task
    if config.grammar.path:
        source = resolve_grammar(config.grammar.path, config.base_dir)
        text = source.read_text(encoding="utf-8")
    else:
        values = prepared.train.data.values
        text = table_grammar(task.n_classes, config.grammar.ops, config.grammar.var_var,
                             (float(values.min()), float(values.max())))
    path = run_dir / "grammar.bnf"
    if not (path.is_file() and path.read_text(encoding="utf-8") == text):
        write_text(path, text)
    grammar = load(path, bindings=task.bindings)
    rng = np.random.default_rng(0)
    evaluator = Evaluator(config, prepared)
    for _ in range(32):  # a grammar that cannot describe this task fails now, not mid-run
        evaluator.tree(grammar.sample(rng))
    return grammar


def _fingerprint(config: TabularConfig) -> str:
    """The configuration minus what may change on resume (workers, generations, out)."""
    run = dataclasses.replace(config.run, workers=1, out="")
    return dump_toml(dataclasses.replace(
        config, run=run, search=dataclasses.replace(config.search, generations=0)))


class _Scorer:
    """Genotypes → signed scores, mapping once per genotype and scoring once per phenotype."""

    def __init__(self, grammar: Grammar, config: TabularConfig, executor: Any) -> None:
        self.grammar, self.config, self.executor = grammar, config, executor
        self.cache: dict[str | None, tuple[float, ...]] = {}
        self.phenotypes: dict[bytes, str | None] = {}

    def phenotype(self, genotype: Ints) -> str | None:
        key = genotype.tobytes()
        if key not in self.phenotypes:
            mapped = self.grammar.map(genotype, max_wraps=self.config.grammar.max_wraps)
            self.phenotypes[key] = None if mapped is None else mapped.phenotype
            if len(self.phenotypes) > 200_000:
                self.phenotypes.clear()
        return self.phenotypes.get(key)

    def __call__(self, genotypes: Ints) -> tuple[Floats, int]:
        texts = [self.phenotype(g) for g in genotypes]
        new = [t for t in dict.fromkeys(texts) if t not in self.cache]
        for text, result in zip(new, map_jobs(self.executor, new), strict=True):
            self.cache[text] = result
        if len(self.cache) > 200_000:
            self.cache = {t: self.cache[t] for t in texts}
        return np.array([self.cache[t] for t in texts], dtype=np.float64), len(new)


def _log_row(config: TabularConfig, pop: Population, evaluations: int,
             seconds: float) -> dict[str, float]:
    from dtcc.tabular.nsga2 import non_dominated_sort

    valid = pop.scores[:, 0] > INVALID
    row: dict[str, float] = {"generation": pop.generation}
    for j, objective in enumerate(config.objectives):
        column = pop.scores[valid, j]
        best = objective.raw(float(column.max())) if column.size else float("nan")
        row[f"best_{objective.name}"] = best
        row[f"mean_{objective.name}"] = (objective.raw(float(column.mean())) if column.size
                                         else float("nan"))
    row["front_size"] = int((non_dominated_sort(pop.scores) == 0).sum())
    row["valid_share"] = float(valid.mean())
    row["evaluations"] = evaluations
    row["seconds"] = round(seconds, 3)
    return row


def _csv(rows: list[dict[str, float]]) -> str:
    out = io.StringIO()
    if rows:
        writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    return out.getvalue()


def _checkpoint(run_dir: Path, stamp: str, pop: Population, rows: list[dict[str, float]]
                ) -> None:
    write_json(run_dir / "checkpoint.json", {"format": CHECKPOINT_FORMAT, "config": stamp,
                                             "search": pop.state(), "log": rows})
    write_text(run_dir / "log.csv", _csv(rows))


def _resume(run_dir: Path, config: TabularConfig,
            stamp: str) -> tuple[Population, list[dict[str, float]]]:
    where = str(run_dir / "checkpoint.json")
    try:
        data = json.loads((run_dir / "checkpoint.json").read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DtccError(where, "no checkpoint to resume (start without --resume)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DtccError(where, f"corrupted checkpoint ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        raise DtccError(where, f"not a {CHECKPOINT_FORMAT} checkpoint")
    if data.get("config") != stamp:
        raise DtccError(where, "was written by a different configuration; resume with the "
                        "run's own config.toml")
    pop = Population.from_state(data["search"], config.search, len(config.objectives))
    rows = data.get("log")
    if not isinstance(rows, list):
        raise DtccError(where, "corrupted checkpoint (log is not a list)")
    return pop, rows


def _start(run_dir: Path, config: TabularConfig, resume: bool) -> None:
    if (run_dir / "checkpoint.json").exists() and not resume:
        raise DtccError(str(run_dir), "already holds a run; pass --resume to continue it or "
                        "choose another --out")
    ensure_writable_dir(run_dir)
    if not resume:
        write_text(run_dir / "config.toml", dump_toml(config))


def _search(config: TabularConfig, scorer: _Scorer, run_dir: Path, resume: bool,
            progress: Callable[[dict[str, float]], None] | None,
            clock: Callable[[], float]) -> tuple[Population, list[dict[str, float]]]:
    """The generational loop with a checkpoint after every generation."""
    stamp, seed, multi = _fingerprint(config), config.run.seed, config.multi_objective
    pop: Population | None = None
    rows: list[dict[str, float]] = []
    if resume:
        pop, rows = _resume(run_dir, config, stamp)
    elapsed0 = float(rows[-1]["seconds"]) if rows else 0.0
    started = clock()
    if pop is None:
        genotypes = initial(config.search, seed)
        scores, count = scorer(genotypes)
        pop = Population(genotypes, scores, 0)
        rows.append(_log_row(config, pop, count, elapsed0 + clock() - started))
        _checkpoint(run_dir, stamp, pop, rows)
        if progress:
            progress(rows[-1])
    while pop.generation < config.search.generations:
        offspring, parents = breed(pop, config.search, multi, seed)
        scores, count = scorer(offspring)
        pop = merge(pop, parents, offspring, scores, multi)
        rows.append(_log_row(config, pop, count, elapsed0 + clock() - started))
        _checkpoint(run_dir, stamp, pop, rows)
        if progress:
            progress(rows[-1])
    return pop, rows


def evolve_tabular(config: TabularConfig | Mapping[str, Any] | str | Path,
                   out_dir: str | Path | None = None, *, resume: bool = False,
                   workers: int | None = None, seed: int | None = None,
                   generations: int | None = None,
                   progress: Callable[[dict[str, float]], None] | None = None,
                   command: str = "", clock: Callable[[], float] = time.monotonic
                   ) -> TabularOutcome:
    """Run (or resume) a tabular search and write its run directory.

    Args:
        config: A TOML path, parsed TOML data, or a ``TabularConfig``.
        out_dir: The run directory (default: the config's ``run.out``).
        resume: Continue the checkpoint in ``out_dir`` (``generations`` may be raised).
        workers: Override ``run.workers``; the result does not depend on it.
        seed: Override ``run.seed``.
        generations: Override ``search.generations``.
        progress: Called with each generation's log row after its checkpoint.
        command: The command line recorded in the policies' provenance.
        clock: Time source for the log's ``seconds`` column.

    Returns:
        The outcome: best policy, front and the scores written to ``metrics.json``.

    Raises:
        DtccError: bad config, unreadable table, grammar unfit for the table, or a run
            directory that already holds a run (without ``resume``).
    """
    from dtcc.tabular.finish import finish

    resolved = resolve_config(config, seed, workers, generations)
    run_dir = Path(out_dir if out_dir is not None else resolved.run.out)
    resolved = dataclasses.replace(resolved, run=dataclasses.replace(resolved.run,
                                                                     out=str(run_dir)))
    prepared = prepare(resolved)
    _start(run_dir, resolved, resume)
    grammar = _grammar(resolved, prepared, run_dir)
    with make_executor(resolved.run.workers, Evaluator, (resolved, prepared)) as executor:
        scorer = _Scorer(grammar, resolved, executor)
        pop, rows = _search(resolved, scorer, run_dir, resume, progress, clock)
    return finish(resolved, prepared, grammar, pop, rows, run_dir, scorer.phenotype, command)
