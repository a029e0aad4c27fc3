"""One differential harness for the twins that exist for speed, held to their references.

dtcc keeps fast twins of three references, each beside its reference's layer:

- **parsers**: ``dtcc.ir.fastparse`` beside the Lark parser ``dtcc.ir.parse``;
- **mappers**: ``dtcc.ge.direct`` (genotype → text and tree in one walk) and
  ``dtcc.ge.genomap`` (genotype → the kernels' arrays) beside ``Grammar.map`` + ``parse``;
- **tree executors**: ``dtcc.rl.closure`` (generated Python), the native kernels' walk of
  ``dtcc.rl.native.lower``'s arrays, and the team loop's ``FlatTree`` beside the reference
  interpreter ``dtcc.ir.interpret``.

Every twin is compared with its reference here on the same inputs: random genotypes of
every shipped grammar (``SHIPPED``), their phenotypes and trees, and observations spread
over each task's scales, edges and NaN included. A twin whose answer differs on one input
fails the harness, whatever the twin's own tests say.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from dtcc.grammar import Grammar, load
from dtcc.resources import grammar_path
from dtcc.tasks import TaskSpec, get_task

__all__ = ["SHIPPED", "Mapped", "mapped", "observations"]

SHIPPED = [
    ("cartpole_orthogonal.bnf", "CartPole-v1", 1024),
    ("cartpole_oblique.bnf", "CartPole-v1", 200),
    ("mountaincar_orthogonal.bnf", "MountainCar-v0", 100),
    ("mountaincar_oblique.bnf", "MountainCar-v0", 100),
    ("mountaincar_continuous.bnf", "MountainCarContinuous-v0", 100),
    ("lunarlander_oblique.bnf", "LunarLander-v3", 100),
    ("lunarlander_continuous.bnf", "LunarLanderContinuous-v3", 100),
]
"""(grammar, task, genotype length) of every shipped gymnasium grammar."""


@dataclass(frozen=True)
class Mapped:
    """One random genotype of a grammar, with the reference mapping's phenotype."""

    task: TaskSpec
    grammar: Grammar
    genotype: np.ndarray
    phenotype: str


def mapped(name: str, env: str, length: int, count: int = 60, seed: int = 7,
           max_wraps: int = 2) -> Iterator[Mapped]:
    """Genotypes of ``name`` that map (by the reference ``Grammar.map``)."""
    task = get_task(env)
    grammar = load(grammar_path(name), bindings={"n_inputs": task.n_inputs,
                                                 "n_actions": task.n_actions})
    rng = np.random.default_rng(seed)
    for _ in range(count):
        genotype = rng.integers(0, 2**30, length)
        mapping = grammar.map(genotype, max_wraps=max_wraps)
        if mapping is not None:
            yield Mapped(task, grammar, genotype, mapping.phenotype)


def observations(task: TaskSpec, count: int = 200, seed: int = 3) -> list[tuple[float, ...]]:
    """Observations over the task's scales (a little beyond), plus zeros, edges and NaN."""
    rng = np.random.default_rng(seed)
    low = np.array([lo for lo, _ in task.scales], dtype=np.float64)
    high = np.array([hi for _, hi in task.scales], dtype=np.float64)
    span = high - low
    rows = [tuple(float(v) for v in rng.uniform(low - 0.1 * span, high + 0.1 * span))
            for _ in range(count)]
    rows.append(tuple(0.0 for _ in low))
    rows.append(tuple(float(v) for v in low))
    rows.append(tuple(float(v) for v in high))
    rows.append(tuple(math.nan if i == 0 else 0.0 for i in range(len(low))))
    return rows
