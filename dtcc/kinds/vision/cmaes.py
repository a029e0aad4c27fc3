"""CMA-ES over the concatenated kernels (the ``cma`` package) as a Search with JSON state.

``cma.CMAEvolutionStrategy`` draws its samples through its ``randn`` option; here that is a
draw from the generation's generator (keyed by seed and generation, as every draw of a
run), so ``ask`` is a pure function of the strategy's state and that generator. The state a
checkpoint keeps is therefore plain data: every generation's scores. ``from_state``
rebuilds the strategy by replaying ask/tell with the same generators, which reproduces
every internal array (mean, step size, covariance, paths) bit for bit; the checkpoint also
holds the mean's and sigma's exact values so a replay that would diverge (another ``cma``
version) is refused with one clear line instead of continuing a different run. ``cma``
minimises; scores are maximised, so it is told their negatives.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import DtccError

__all__ = ["CMASettings", "KernelCMA"]

STATE_FORMAT = "dtcc.cmaes/1"


class _Normal:
    """``randn(lam, n)`` from whichever generator the current generation set."""

    def __init__(self) -> None:
        self.rng = np.random.default_rng(0)

    def __call__(self, *shape: int) -> NDArray[np.float64]:
        return self.rng.standard_normal(shape)


@dataclass(frozen=True)
class CMASettings:
    """What a CMA-ES search is built from, and each generation's generator for its replay."""

    dim: int
    lam: int
    sigma: float
    rng_for: Callable[[int], np.random.Generator]
    """Generation g's generator (the run's, so a replay draws what the run drew)."""


class KernelCMA:
    """CMA-ES with mean 0, sigma ``sigma`` and ``lam`` samples per generation."""

    def __init__(self, dim: int, lam: int = 50, sigma: float = 0.1) -> None:
        import cma

        self.dim, self.lam, self.sigma0 = dim, lam, sigma
        self._normal = _Normal()
        options = {"popsize": lam, "randn": self._normal, "seed": math.nan, "verbose": -9,
                   "verb_log": 0, "verb_disp": 0, "maxiter": 10 ** 9, "tolfun": 0,
                   "tolx": 0, "tolflatfitness": 10 ** 9, "tolstagnation": 10 ** 9}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es = cma.CMAEvolutionStrategy(np.zeros(dim), sigma, options)
        self.told: list[list[float]] = []
        self._asked: list[NDArray[np.float64]] | None = None

    def ask(self, rng: np.random.Generator) -> NDArray[np.float64]:
        """``lam`` genomes, one per row."""
        self._normal.rng = rng
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self._asked = [np.asarray(x, dtype=np.float64) for x in self.es.ask()]
        return np.stack(self._asked)

    def tell(self, scores: list[float]) -> None:
        """Scores of the last ask's genomes (higher is better)."""
        if self._asked is None or len(scores) != len(self._asked):
            raise ValueError("tell needs one score per asked genome")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es.tell(self._asked, [-float(s) for s in scores])
        self.told.append([float(s) for s in scores])
        self._asked = None

    def state(self) -> dict[str, Any]:
        """The scores told so far, plus the mean and sigma they lead to (a replay check)."""
        return {"format": STATE_FORMAT, "told": self.told,
                "mean": [float(v) for v in self.es.mean], "sigma": float(self.es.sigma)}

    @classmethod
    def from_state(cls, settings: CMASettings, state: Mapping[str, Any]) -> KernelCMA:
        """Replay the told generations (``settings.rng_for(g)``: generation g's generator)."""
        if state.get("format") != STATE_FORMAT or not isinstance(state.get("told"), list):
            raise DtccError("checkpoint.json", "corrupted checkpoint (CMA-ES state)")
        search = cls(settings.dim, settings.lam, settings.sigma)
        for g, scores in enumerate(state["told"]):
            search.ask(settings.rng_for(g))
            search.tell([float(s) for s in scores])
        same = ([float(v) for v in search.es.mean] == state.get("mean")
                and float(search.es.sigma) == state.get("sigma"))
        if not same:
            raise DtccError("checkpoint.json", "the CMA-ES replay does not reach the saved "
                                               "mean and sigma (another cma version?)")
        return search
