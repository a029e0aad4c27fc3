"""One harness for every Search: the five optimisers hold to the seam in ``dtcc.run.search``.

For each: ``from_state(settings, state)`` of a search stopped after some generations asks
exactly what the uninterrupted search asks next, and reports the same state — the property
a resumed run rests on. Scores are a fixed function of the candidates, so the test needs no
environment.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from dtcc.ge import GEParams, GrammaticalEvolution
from dtcc.kinds.continuous.umda import UMDA, UMDASettings
from dtcc.kinds.tabular.config import SearchSettings
from dtcc.kinds.tabular.search import TableSearch, TableSettings
from dtcc.kinds.vision.cmaes import CMASettings, KernelCMA
from dtcc.kinds.vision.gp import GPParams, TreeGP
from dtcc.rl.coevo_params import CoevoParams
from dtcc.run.search import Search


def _rng(g: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(11, spawn_key=(g,)))


def _numbers(candidates: Any) -> list[float]:
    """A deterministic score per candidate (its values' sum, or its text's length)."""
    out = []
    for c in candidates:
        try:
            out.append(float(np.sum(np.asarray(c, dtype=np.float64))))
        except (TypeError, ValueError):
            out.append(float(len(repr(c)) % 17))
    return out


def _table_scores(candidates: Any) -> Any:
    values = np.asarray(_numbers(candidates))
    return np.stack([values, -values % 7], axis=1)


@dataclass(frozen=True)
class Seam:
    name: str
    cls: Any
    settings: Any
    fresh: Callable[[], Any]
    score: Callable[[Any], Any] = _numbers


SEAMS = [
    Seam("ge", GrammaticalEvolution, GEParams(n_p=8, genotype_length=12, codon_max=50),
         lambda: GrammaticalEvolution(GEParams(n_p=8, genotype_length=12, codon_max=50))),
    Seam("umda", UMDA, UMDASettings(CoevoParams(n_actions=3, population=10, selection=3),
                                    ((-1.0, 1.0), (0.0, 2.0))),
         lambda: UMDA(CoevoParams(n_actions=3, population=10, selection=3),
                      ((-1.0, 1.0), (0.0, 2.0)))),
    Seam("table", TableSearch, TableSettings(SearchSettings(n_p=8, genotype_length=10), 2, True),
         lambda: TableSearch(SearchSettings(n_p=8, genotype_length=10), True), _table_scores),
    Seam("cma", KernelCMA, CMASettings(12, 6, 0.1, _rng), lambda: KernelCMA(12, 6, 0.1)),
    Seam("gp", TreeGP, GPParams(population=6, tournament=3, n_inputs=4, n_actions=3),
         lambda: TreeGP(GPParams(population=6, tournament=3, n_inputs=4, n_actions=3))),
]


@pytest.mark.parametrize("seam", SEAMS, ids=[s.name for s in SEAMS])
def test_from_state_continues_exactly(seam: Seam) -> None:
    whole, part = seam.fresh(), seam.fresh()
    assert isinstance(whole, Search)
    for g in range(3):
        for search in (whole, part):
            search.tell(seam.score(search.ask(_rng(g))))
    resumed = seam.cls.from_state(seam.settings, json.loads(json.dumps(part.state())))
    assert resumed.state() == whole.state()
    ahead, behind = whole.ask(_rng(3)), resumed.ask(_rng(3))
    assert repr(np.asarray(ahead, dtype=object).tolist()) == \
        repr(np.asarray(behind, dtype=object).tolist())
