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

The run is the framework's seams composed: ``TableSearch`` (best-wise GE or NSGA-II) as the
Search, ``dtcc.tabular.problem.TableEvaluator`` (vectorised fold scores) as the Evaluator
behind ``map_jobs``, and ``dtcc.run.RunDir`` with ``drive`` for the directory and the loop.

Determinism: the folds come from ``SeedSequence(seed, spawn_key=(3,))`` and generation
``g`` breeds from ``(0, g)``; evaluation draws nothing, so the result is the same for any
number of workers and across an interrupted and resumed run.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dtcc.artifacts import write_text
from dtcc.errors import DtccError
from dtcc.grammar import Grammar, load
from dtcc.run import Reporter, RunDir, Saved, drive, make_executor, map_jobs
from dtcc.run.rundir import check_rows
from dtcc.tabular.config import TabularConfig, dump_toml, from_dict, load_tabular_config
from dtcc.tabular.finish import TabularOutcome, finish
from dtcc.tabular.grammar import table_grammar
from dtcc.tabular.nsga2 import non_dominated_sort
from dtcc.tabular.objectives import INVALID
from dtcc.tabular.problem import Prepared, TableEvaluator, prepare
from dtcc.tabular.search import ScoredPopulation, TableSearch, generation_rng
from dtcc.workspace import resolve_grammar

__all__ = ["KIND", "TabularOutcome", "evolve_tabular", "resolve_config"]

KIND = "tabular"
Floats = NDArray[np.float64]
Ints = NDArray[np.int64]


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
    evaluator = TableEvaluator(config, prepared)
    for _ in range(32):  # a grammar that cannot describe this task fails now, not mid-run
        evaluator.tree(grammar.sample(rng))
    return grammar


class _Scorer:
    """Genotypes → signed scores, mapping once per genotype and scoring once per phenotype."""

    def __init__(self, grammar: Grammar, config: TabularConfig) -> None:
        self.grammar, self.config = grammar, config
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

    def __call__(self, genotypes: Ints, executor: Executor) -> tuple[Floats, int]:
        texts = [self.phenotype(g) for g in genotypes]
        new = [t for t in dict.fromkeys(texts) if t not in self.cache]
        for text, result in zip(new, map_jobs(executor, new), strict=True):
            self.cache[text] = result
        if len(self.cache) > 200_000:
            self.cache = {t: self.cache[t] for t in texts}
        return np.array([self.cache[t] for t in texts], dtype=np.float64), len(new)


@dataclass
class TabularGenerations:
    """The table search and its scorer: one :meth:`step` is one generation."""

    config: TabularConfig
    search: TableSearch
    scorer: _Scorer | None = None
    per_generation: int = field(init=False)

    def __post_init__(self) -> None:
        self.per_generation = self.config.search.n_p

    def done(self) -> int:
        """Generations merged into the population so far."""
        return self.search.next_generation

    def step(self, executor: Executor, on_result: Callable[[int], None]) -> dict[str, Any]:
        """Breed (or draw generation 0), score the new phenotypes, merge."""
        if self.scorer is None:
            raise RuntimeError("the scorer is attached when the executor exists")
        rng = generation_rng(self.config.run.seed, self.search.next_generation)
        genotypes = self.search.ask(rng)
        scores, _ = self.scorer(genotypes, executor)
        count = self._new_trees(genotypes)
        on_result(count)
        self.search.tell(scores)
        assert self.search.population is not None
        return _log_row(self.config, self.search.population, count)

    def _new_trees(self, genotypes: Ints) -> int:
        """Distinct trees asked that the population does not hold: the log's evaluations.

        A function of the search state alone, so the column is the same whether or not the
        run was resumed (the scorer's cache, which may skip even more work, is not).
        """
        assert self.scorer is not None
        phenotype = self.scorer.phenotype
        held = set() if self.search.population is None else {
            phenotype(g) for g in self.search.population.genotypes}
        return len({phenotype(g) for g in genotypes} - held - {None})

    def state(self) -> dict[str, Any]:
        """The population."""
        return {"search": self.search.state()}

    def summary(self, row: dict[str, Any]) -> str:
        """Each objective's best."""
        return "  ".join(f"{o.name} {row[f'best_{o.name}']:.4g}" for o in self.config.objectives)


def _log_row(config: TabularConfig, pop: ScoredPopulation, evaluations: int) -> dict[str, Any]:
    valid = pop.scores[:, 0] > INVALID
    row: dict[str, Any] = {}
    for j, objective in enumerate(config.objectives):
        column = pop.scores[valid, j]
        # No valid tree yet: the log shows the invalid score rather than NaN (JSON has none).
        row[f"best_{objective.name}"] = objective.raw(float(column.max()) if column.size
                                                      else INVALID)
        row[f"mean_{objective.name}"] = objective.raw(float(column.mean()) if column.size
                                                      else INVALID)
    row["front_size"] = int((non_dominated_sort(pop.scores) == 0).sum())
    row["valid_share"] = float(valid.mean())
    row["evaluations"] = evaluations
    return row


def _fingerprint(config: TabularConfig) -> str:
    """The configuration minus what may change on resume (workers, generations, out)."""
    run = dataclasses.replace(config.run, workers=1, out="")
    return dump_toml(dataclasses.replace(
        config, run=run, search=dataclasses.replace(config.search, generations=0)))


def _legacy(data: dict[str, Any]) -> tuple[str, Saved] | None:
    """A ``dtcc.tabular.checkpoint/1`` file (before the run framework), read as today's."""
    if data.get("format") != "dtcc.tabular.checkpoint/1":
        return None
    return str(data.get("config")), Saved({"search": data.get("search")},
                                          check_rows(data.get("log"), "checkpoint.json"))


def _restore(config: TabularConfig, saved: Saved | None) -> TableSearch:
    multi = config.multi_objective
    if saved is None:
        return TableSearch(config.search, multi)
    population = ScoredPopulation.from_state(saved.part("search"), config.search,
                                       len(config.objectives))
    return TableSearch(config.search, multi, population)


class _ProgressReporter(Reporter):
    """Adapts the old ``progress(row)`` callback of ``evolve_tabular`` to a Reporter."""

    def __init__(self, progress: Callable[[dict[str, Any]], None]) -> None:
        self.progress = progress

    def generation(self, row: dict[str, Any], summary: str) -> None:
        """Hand the row on."""
        self.progress(row)


def evolve_tabular(config: TabularConfig | Mapping[str, Any] | str | Path,
                   out_dir: str | Path | None = None, *, resume: bool = False,
                   force: bool = False, workers: int | None = None, seed: int | None = None,
                   generations: int | None = None,
                   progress: Callable[[dict[str, Any]], None] | None = None,
                   reporter: Reporter | None = None,
                   command: str = "", clock: Callable[[], float] = time.monotonic
                   ) -> TabularOutcome:
    """Run (or resume) a tabular search and write its run directory.

    Args:
        config: A TOML path, parsed TOML data, or a ``TabularConfig``.
        out_dir: The run directory (default: the config's ``run.out``).
        resume: Continue the checkpoint in ``out_dir`` (``generations`` may be raised).
        force: Start over in ``out_dir`` even if it holds a run or other files.
        workers: Override ``run.workers``; the result does not depend on it.
        seed: Override ``run.seed``.
        generations: Override ``search.generations``.
        progress: Called with each generation's log row after its checkpoint.
        reporter: Progress callbacks (used instead of ``progress`` when given).
        command: The command line recorded in the policies' provenance.
        clock: Time source for the log's ``seconds`` column.

    Returns:
        The outcome: best policy, front and the scores written to ``metrics.json``.

    Raises:
        DtccError: bad config, unreadable table, grammar unfit for the table, a run
            directory in use, or one that already holds a run (without ``resume``).
    """
    resolved = resolve_config(config, seed, workers, generations)
    run_dir = RunDir(out_dir if out_dir is not None else resolved.run.out)
    resolved = dataclasses.replace(resolved, run=dataclasses.replace(resolved.run,
                                                                     out=str(run_dir.path)))
    prepared = prepare(resolved)
    saved = run_dir.open(KIND, dump_toml(resolved), _fingerprint(resolved), resume=resume,
                         force=force, legacy=_legacy)
    with run_dir:
        grammar = _grammar(resolved, prepared, run_dir.path)
        steps = TabularGenerations(resolved, _restore(resolved, saved))
        steps.scorer = _Scorer(grammar, resolved)
        rows = list(saved.rows) if saved else []
        if reporter is None and progress is not None:
            reporter = _ProgressReporter(progress)
        drive(steps, run_dir, rows, resolved.search.generations + 1,
              lambda: make_executor(resolved.run.workers, TableEvaluator, (resolved, prepared)),
              reporter, clock)
        population = steps.search.population
        if population is None:
            raise DtccError(str(run_dir.path), "the search stopped before its first generation")
        return finish(resolved, prepared, grammar, population, rows, run_dir.path,
                      steps.scorer.phenotype, command)
