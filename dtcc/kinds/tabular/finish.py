"""After the search: the Pareto front as policies, the best one tested, compiled and drawn.

The front is the set of distinct trees of the final population that no other tree beats on
every objective. ``best.policy.json`` is the front's best tree by the objective
``fitness.select`` names (ties: lower M, then the phenotype text), as the thesis picks its
multi-objective tree by the prognostic agreement. Only now is the held-out test fold read.

The compiled files come from ``simplified.policy.json``: the proven passes (algebra,
dead branches, merging splits whose sides decide alike) applied to the best tree, checked
here to decide every row of the table exactly as the evolved tree does.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dtcc.artifacts import write_json, write_text
from dtcc.emit import render
from dtcc.errors import DtccError
from dtcc.grammar import Grammar
from dtcc.ir import parse
from dtcc.ir.nodes import Tree
from dtcc.kinds.tabular.build import make_policy, table_metrics
from dtcc.kinds.tabular.config import TabularConfig
from dtcc.kinds.tabular.nsga2 import non_dominated_sort
from dtcc.kinds.tabular.objectives import NO_SCORE, Objective, metric_value
from dtcc.kinds.tabular.plots import leaf_histograms, pareto_plot
from dtcc.kinds.tabular.problem import Part, Prepared, numeric_predictions
from dtcc.kinds.tabular.search import ScoredPopulation
from dtcc.kinds.tabular.vector import leaf_ids, predict
from dtcc.metrics import complexity
from dtcc.passes import algebra, deadcode, merge
from dtcc.policy import Policy

__all__ = ["TabularOutcome", "finish"]

Ints = NDArray[np.int64]
PASSES = ["algebra", "deadcode", "merge"]


@dataclass
class TabularOutcome:
    """What a run produced: its directory, best policy, front and scores."""

    run_dir: Path
    best: Policy | None
    front: list[Policy] = field(default_factory=list)
    metrics: dict[str, Any] = field(default_factory=dict)
    log: list[dict[str, Any]] = field(default_factory=list)


def _front(pop: ScoredPopulation, phenotype: Callable[[Ints], str | None],
           config: TabularConfig) -> list[tuple[str, Ints, NDArray[np.float64]]]:
    """The first front, one tree per score vector, best by the selected objective first."""
    valid = np.flatnonzero(pop.scores[:, 0] > NO_SCORE)
    rank = non_dominated_sort(pop.scores[valid])
    found: dict[str, tuple[str, Ints, NDArray[np.float64]]] = {}
    for i in valid[rank == 0].tolist():
        text = phenotype(pop.genotypes[i])
        if text is not None and text not in found:
            found[text] = (text, pop.genotypes[i], pop.scores[i])
    j = [o.name for o in config.objectives].index(config.select)

    def key(item: tuple[str, Ints, NDArray[np.float64]]) -> tuple[float, float, str]:
        return (-item[2][j], complexity(merge(parse(item[0]))), item[0])

    # One tree per distinct score vector: the simplest (lowest M) of the trees that tie.
    kept: dict[tuple[float, ...], tuple[str, Ints, NDArray[np.float64]]] = {}
    for item in sorted(found.values(), key=key):
        kept.setdefault(tuple(item[2].tolist()), item)
    return list(kept.values())


def _objective_values(config: TabularConfig, prepared: Prepared, tree: Tree,
                      part: Part, folds: list[Ints]) -> dict[str, list[float]]:
    pred = predict(tree, leaf_ids(tree, part.x))
    values = numeric_predictions(pred, prepared.task)
    m = complexity(merge(tree))
    return {o.name: [metric_value(o, part.data, rows, pred, values, m) for rows in folds]
            for o in config.objectives}


def _scores(config: TabularConfig, prepared: Prepared, tree: Tree,
            signed: NDArray[np.float64]) -> dict[str, Any]:
    """Fold, aggregated training and test scores of one tree, in raw units."""
    test = prepared.test
    everything = np.arange(test.x.shape[0], dtype=np.int64)
    return {
        "train_folds": _objective_values(config, prepared, tree, prepared.train,
                                         list(prepared.folds)),
        "train": {o.name: o.raw(float(s)) for o, s in zip(config.objectives, signed,
                                                         strict=True)},
        "test": {name: v[0] for name, v in _objective_values(
            config, prepared, tree, test, [everything]).items()},
        "test_table": table_metrics(tree, test.x, test.data),
        "train_table": table_metrics(tree, prepared.train.x, prepared.train.data),
    }


def _policy_metrics(config: TabularConfig, scores: dict[str, Any]) -> dict[str, Any]:
    table = scores["test_table"]
    headline = table.get("accuracy", table.get("mse"))
    return {"train_mean": scores["train"][config.select], "test_mean": headline,
            "test_episodes": table["rows"]}


def _simplified(best: Policy, prepared: Prepared) -> Policy:
    """The proven passes on the best tree, verified on every row of the table."""
    tree = best.program.tree
    final = merge(deadcode(algebra(tree)))
    scaled = np.vstack([prepared.train.x, prepared.test.x])
    before, after = predict(tree, leaf_ids(tree, scaled)), predict(final, leaf_ids(final, scaled))
    if not np.array_equal(before, after):
        raise AssertionError("simplification changed a decision on the table (a dtcc bug)")
    simplified = best.with_tree(prepared.task.program(final), passes=["merge", *PASSES])
    from dtcc.kinds.tabular.build import leaf_table

    return Policy(simplified.program, leaf_table(final, prepared.train.x, prepared.train.data),
                  simplified.metrics, simplified.provenance)


def _axis(objective: Objective, config: TabularConfig) -> str:
    if objective.metric == "complexity":
        return f"{objective.name} (complexity M, lower is better)"
    return f"{objective.name} (training, {config.fitness.aggregate} fold)"


def _plots(config: TabularConfig, pop: ScoredPopulation, front: list[dict[str, Any]],
           best: Policy, prepared: Prepared, run_dir: Path) -> None:
    objectives = config.objectives
    valid = pop.scores[pop.scores[:, 0] > NO_SCORE]
    if len(objectives) >= 2:
        a, b = objectives[0], objectives[1]
        axes = (_axis(a, config), _axis(b, config))
        points = [(a.raw(float(r[0])), b.raw(float(r[1]))) for r in valid]
        front_points = [(f["train"][a.name], f["train"][b.name]) for f in front]
    else:
        a = objectives[0]
        axes = ("complexity M", _axis(a, config))
        points = []
        front_points = [(f["complexity_M"], f["train"][a.name]) for f in front]
    pareto_plot(run_dir / "pareto.png", axes, points, front_points, front_points[0],
                prepared.task.id)
    classes = list(prepared.task.classes) or ["rows"]
    counts = [(f"leaf {k}: {best.program.outputs.names[s.action] if s.action is not None else ''}",
               list(s.visits)) for k, s in sorted(best.leaves.items())]
    leaf_histograms(run_dir / "leaves.png", classes, counts,
                    f"{prepared.task.id}: training rows per leaf")


def finish(config: TabularConfig, prepared: Prepared, grammar: Grammar, pop: ScoredPopulation,
           rows: list[dict[str, Any]], run_dir: Path,
           phenotype: Callable[[Ints], str | None], command: str = "") -> TabularOutcome:
    """Write the front, the best and simplified policies, compiled code, plots, metrics."""
    train = (prepared.train.x, prepared.train.data)
    policies: list[Policy] = []
    summaries: list[dict[str, Any]] = []
    (run_dir / "front").mkdir(exist_ok=True)
    for n, (text, genotype, signed) in enumerate(_front(pop, phenotype, config)):
        # Merging splits whose sides decide alike keeps every decision; M was scored so.
        tree = merge(parse(text, prepared.task.signature))
        scores = _scores(config, prepared, tree, signed)
        policy = make_policy(prepared.task, tree, grammar, train=train,
                             genotype=[int(c) for c in genotype], phenotype=text,
                             seed=config.run.seed, generation=pop.generation,
                             metrics=_policy_metrics(config, scores), passes=["merge"],
                             command=command)
        policy.save(run_dir / "front" / f"front_{n:02d}.policy.json")
        policies.append(policy)
        summaries.append({"phenotype": text, **scores,
                          "complexity_M": complexity(tree), "file": f"front/front_{n:02d}"
                          ".policy.json"})
    if not policies:
        raise DtccError(str(run_dir), "no genotype of the final population maps to a tree; "
                        "raise search.genotype_length or grammar.max_wraps")
    best = policies[0]
    best.save(run_dir / "best.policy.json")
    simplified = _simplified(best, prepared)
    simplified.save(run_dir / "simplified.policy.json")
    for target in ("python", "c", "markdown"):
        for name, text in render(simplified, target, "policy").items():
            write_text(run_dir / name, text)
    _plots(config, pop, summaries, simplified, prepared, run_dir)
    metrics = {"task": prepared.task.id, "select": config.select,
               "aggregate": config.fitness.aggregate, "rows": prepared.table.rows,
               "train_rows": int(prepared.train.x.shape[0]),
               "test_rows": int(prepared.test.x.shape[0]), "best": summaries[0],
               "simplified_M": complexity(simplified.program.tree), "front": summaries}
    write_json(run_dir / "metrics.json", metrics)
    return TabularOutcome(run_dir, best, policies, metrics, rows)
