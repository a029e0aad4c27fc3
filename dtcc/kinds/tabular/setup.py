"""What a tabular run resolves around its loop: config, fingerprint, grammar, scorer.

The scorer is the parent's side of the Evaluator seam: it maps each genotype once, sends
only phenotypes it has not scored before to the workers (``TableEvaluator`` jobs are
phenotype texts), and keeps the answers, since a population repeats trees a lot.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dtcc.artifacts import write_text
from dtcc.config import fingerprint as config_fingerprint
from dtcc.grammar import Grammar, load
from dtcc.ir.limits import DepthError
from dtcc.kinds.tabular.config import TabularConfig, dump_toml, from_dict, load_tabular_config
from dtcc.kinds.tabular.grammar import table_grammar
from dtcc.kinds.tabular.problem import Prepared, TableEvaluator
from dtcc.kinds.workspace import resolve_grammar
from dtcc.run import Saved, map_jobs
from dtcc.run.rundir import check_rows

__all__ = ["PhenotypeScorer", "fingerprint", "legacy", "resolve_config", "run_grammar"]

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
    given: dict[str, Any] = {key: value for key, value in (("seed", seed), ("workers", workers),
                                           ("generations", generations)) if value is not None}
    return dataclasses.replace(resolved, run=dataclasses.replace(resolved.run, **given))


def run_grammar(config: TabularConfig, prepared: Prepared, run_dir: Path) -> Grammar:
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
        try:
            evaluator.tree(grammar.sample(rng))
        except DepthError:  # describes it, but too deeply: such trees score invalid
            continue
    return grammar


class PhenotypeScorer:
    """Genotypes → signed scores, mapping once per genotype and scoring once per phenotype."""

    def __init__(self, grammar: Grammar, config: TabularConfig) -> None:
        self.grammar, self.config = grammar, config
        self.cache: dict[str | None, tuple[float, ...]] = {}
        self.phenotypes: dict[bytes, str | None] = {}

    def phenotype(self, genotype: Ints) -> str | None:
        """The genotype's phenotype text (None if it maps to nothing), cached."""
        key = genotype.tobytes()
        if key not in self.phenotypes:
            mapped = self.grammar.map(genotype, max_wraps=self.config.grammar.max_wraps)
            self.phenotypes[key] = None if mapped is None else mapped.phenotype
            if len(self.phenotypes) > 200_000:
                self.phenotypes.clear()
        return self.phenotypes.get(key)

    def __call__(self, genotypes: Ints, executor: Executor) -> tuple[Floats, int]:
        """Scores of the genotypes and how many phenotypes were new to the cache."""
        texts = [self.phenotype(g) for g in genotypes]
        new = [t for t in dict.fromkeys(texts) if t not in self.cache]
        for text, result in zip(new, map_jobs(executor, new), strict=True):
            self.cache[text] = result
        if len(self.cache) > 200_000:
            self.cache = {t: self.cache[t] for t in texts}
        return np.array([self.cache[t] for t in texts], dtype=np.float64), len(new)


def fingerprint(config: TabularConfig) -> str:
    """The identity a checkpoint records (``dtcc.config.fingerprint``)."""
    return config_fingerprint(config, dump_toml)


def legacy(data: dict[str, Any]) -> tuple[str, Saved] | None:
    """A ``dtcc.tabular.checkpoint/1`` file (before the run framework), read as today's."""
    if data.get("format") != "dtcc.tabular.checkpoint/1":
        return None
    return str(data.get("config")), Saved({"search": data.get("search")},
                                          check_rows(data.get("log"), "checkpoint.json"))
