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
Search, ``dtcc.kinds.tabular.problem.TableEvaluator`` (vectorised fold scores) as the Evaluator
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

from dtcc.errors import DtccError
from dtcc.grammar import Grammar
from dtcc.kinds.tabular.config import TabularConfig, dump_toml
from dtcc.kinds.tabular.finish import TabularOutcome, finish
from dtcc.kinds.tabular.nsga2 import non_dominated_sort
from dtcc.kinds.tabular.objectives import NO_SCORE
from dtcc.kinds.tabular.problem import Prepared, TableEvaluator, prepare
from dtcc.kinds.tabular.search import (
    ScoredPopulation,
    TableSearch,
    TableSettings,
    generation_rng,
)
from dtcc.kinds.tabular.setup import (
    PhenotypeScorer,
    fingerprint,
    legacy,
    resolve_config,
    run_grammar,
)
from dtcc.run import Reporter, RunDir, RunOutcome, Saved
from dtcc.run.plan import Plan, run_plan

__all__ = ["KIND", "TabularBest", "TabularOutcome", "evolve_tabular", "finish_tabular",
           "resolve_config", "search_tabular"]

KIND = "tabular"
Floats = NDArray[np.float64]
Ints = NDArray[np.int64]


@dataclass
class TabularGenerations:
    """The table search and its scorer: one :meth:`step` is one generation."""

    config: TabularConfig
    search: TableSearch
    grammar: Grammar
    prepared: Prepared
    scorer: PhenotypeScorer | None = None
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

    @property
    def best(self) -> TabularBest | None:
        """The population so far, with what scoring it needs (None before generation 0)."""
        population = self.search.population
        if population is None or self.scorer is None:
            return None
        return TabularBest(population, self.grammar, self.prepared, self.scorer.phenotype)

    def state(self) -> dict[str, Any]:
        """The population."""
        return {"search": self.search.state()}

    def summary(self, row: dict[str, Any]) -> str:
        """The tree the run would choose now (best by ``fitness.select``): all its scores.

        Each objective's best over the population would show ``M 0`` every generation (a
        lone leaf is always simplest), which says nothing about the chosen tree.
        """
        objectives, pop = self.config.objectives, self.search.population
        if pop is None:
            return ""
        names = [o.name for o in objectives]
        j = names.index(self.config.fitness.select) if self.config.fitness.select else 0
        i = int(np.argmax(pop.scores[:, j]))
        scores = "  ".join(f"{o.name} {o.raw(float(pop.scores[i, k])):.4g}"
                           for k, o in enumerate(objectives))
        return f"best by {names[j]}: {scores}  front {row['front_size']}"


def _log_row(config: TabularConfig, pop: ScoredPopulation, evaluations: int) -> dict[str, Any]:
    valid = pop.scores[:, 0] > NO_SCORE
    row: dict[str, Any] = {}
    for j, objective in enumerate(config.objectives):
        column = pop.scores[valid, j]
        # No valid tree yet: the log shows the invalid score rather than NaN (JSON has none).
        row[f"best_{objective.name}"] = objective.raw(float(column.max()) if column.size
                                                      else NO_SCORE)
        row[f"mean_{objective.name}"] = objective.raw(float(column.mean()) if column.size
                                                      else NO_SCORE)
    row["front_size"] = int((non_dominated_sort(pop.scores) == 0).sum())
    row["valid_share"] = float(valid.mean())
    row["evaluations"] = evaluations
    return row


def _restore(config: TabularConfig, saved: Saved | None) -> TableSearch:
    settings = TableSettings(config.search, len(config.objectives), config.multi_objective)
    if saved is None:
        return TableSearch(settings.search, settings.multi)
    return TableSearch.from_state(settings, saved.part("search"))


@dataclass(frozen=True)
class TabularBest:
    """What the finish step needs from a search: its population, grammar and table."""

    population: ScoredPopulation
    grammar: Grammar
    prepared: Prepared
    phenotype: Callable[[Ints], str | None]


def search_tabular(config: TabularConfig, run_dir: RunDir, *, resume: bool = False,
                   force: bool = False, reporter: Reporter | None = None,
                   clock: Callable[[], float] = time.monotonic) -> RunOutcome[TabularBest]:
    """Run (or resume) the generations of a tabular search; no outputs are written here."""
    config = dataclasses.replace(config, run=dataclasses.replace(config.run,
                                                                 out=str(run_dir.path)))
    prepared = prepare(config)

    def build(saved: Saved | None) -> TabularGenerations:
        grammar = run_grammar(config, prepared, run_dir.path)  # written once the dir is ours
        steps = TabularGenerations(config, _restore(config, saved), grammar=grammar,
                                   prepared=prepared)
        steps.scorer = PhenotypeScorer(grammar, config)
        return steps

    plan = Plan(KIND, dump_toml(config), fingerprint(config), config.run.generations,
                config.run.workers, build, TableEvaluator, (config, prepared), legacy=legacy)
    return run_plan(plan, run_dir, resume=resume, force=force, reporter=reporter, clock=clock)


def finish_tabular(config: TabularConfig, outcome: RunOutcome[TabularBest],
                   command: str = "") -> TabularOutcome:
    """Write a finished search's front, policies, compiled code, figures and metrics."""
    best = outcome.best
    if best is None:
        raise DtccError(str(outcome.run_dir.path), "the search stopped before its first "
                        "generation")
    config = dataclasses.replace(config, run=dataclasses.replace(
        config.run, out=str(outcome.run_dir.path)))
    return finish(config, best.prepared, best.grammar, best.population, outcome.rows,
                  outcome.run_dir.path, best.phenotype, command)


def evolve_tabular(config: TabularConfig | Mapping[str, Any] | str | Path,
                   out_dir: str | Path | None = None, *, resume: bool = False,
                   force: bool = False, workers: int | None = None, seed: int | None = None,
                   generations: int | None = None, reporter: Reporter | None = None,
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
        generations: Override ``run.generations``.
        reporter: Progress callbacks (``dtcc.run.progress.ConsoleReporter`` draws them).
        command: The command line recorded in the policies' provenance.
        clock: Time source for the log's ``seconds`` column.

    Returns:
        The outcome: best policy, front and the scores written to ``metrics.json``.

    Raises:
        DtccError: bad config, unreadable table, grammar unfit for the table, a run
            directory in use, one that already holds a run (without ``resume``), or a run
            stopped by Ctrl-C (its checkpoint is kept; nothing final is written).
    """
    resolved = resolve_config(config, seed, workers, generations)
    run_dir = RunDir(out_dir if out_dir is not None else resolved.run.out)
    with run_dir:
        outcome = search_tabular(resolved, run_dir, resume=resume, force=force,
                                 reporter=reporter, clock=clock)
        if not outcome.finished:
            raise DtccError(str(run_dir.path), "stopped before the last generation "
                            "(checkpoint written); continue with resume")
        return finish_tabular(resolved, outcome, command)
