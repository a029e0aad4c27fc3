"""UMDA_c^G (thesis chapter 4.2.2) as an ask/tell optimiser over sets of continuous actions.

An individual is an ``n_a × s_a`` array: ``n_a`` slots, each a continuous action of the
task's ``s_a`` components. Every component has its own normal marginal: ``ask`` samples the
population from the product of the marginals; ``tell`` ranks the population and
re-estimates each marginal's mean and standard deviation by maximum likelihood from the
best ``k`` (the ``1/k`` variance), exactly as chapter 4.2.2 states UMDA_c^G: the samples are
used raw and the environment clips the actions it receives. ``CoevoParams.clip`` is dtcc's
variant: samples are clipped to the task's action bounds first, so the stored sets are the
actions actually taken — but the marginals are then re-estimated from clipped values, which
piles mass on the bounds and shrinks the standard deviation there.

Like ``GrammaticalEvolution`` the object holds no random generator: the caller passes one
per generation, spawned from the run's ``SeedSequence``, so the JSON :meth:`state` is all a
checkpoint needs for a resumed run to continue identically.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import ConfigError, DtccError
from dtcc.rl.coevo_params import CoevoParams

__all__ = ["STATE_FORMAT", "UMDA", "UMDASettings"]

STATE_FORMAT = "dtcc.umda/1"
"""The ``format`` tag of :meth:`UMDA.state` dictionaries."""

Array = NDArray[np.float64]


@dataclass(frozen=True)
class UMDASettings:
    """What a UMDA search is built from: the ``[coevo]`` parameters and the action bounds."""

    coevo: CoevoParams
    bounds: tuple[tuple[float, float], ...]


class UMDA:
    """Univariate marginal Gaussian EDA over action sets (optionally clipped to bounds).

    Attributes:
        history: One ``(mean, std)`` pair of ``n_a × s_a`` nested lists per generation asked
            so far, over the population sampled in it (Figures 4.5–4.6 plot these).
    """

    def __init__(self, params: CoevoParams, bounds: Sequence[tuple[float, float]]) -> None:
        """A fresh search: every marginal starts at ``N(init_mean, init_std)``.

        Args:
            params: Population, selection and slot counts and the initial distribution.
            bounds: ``(low, high)`` per action component (``s_a`` of them).
        """
        if not bounds:
            raise ConfigError("coevo", "UMDA needs at least one action component")
        self.params = params
        self.low = np.array([lo for lo, _ in bounds], dtype=np.float64)
        self.high = np.array([hi for _, hi in bounds], dtype=np.float64)
        shape = (params.n_actions, len(bounds))
        self.mean: Array = np.full(shape, params.init_mean, dtype=np.float64)
        self.std: Array = np.full(shape, params.init_std, dtype=np.float64)
        self.generation = 0
        """Generations told so far; also the index of the Generator ``ask`` expects next."""
        self.history: list[tuple[list[list[float]], list[list[float]]]] = []
        self._pending: Array | None = None

    @property
    def shape(self) -> tuple[int, int]:
        """``(n_a, s_a)`` of one action set."""
        return (int(self.mean.shape[0]), int(self.mean.shape[1]))

    @property
    def awaiting_fitness(self) -> bool:
        """Whether ``ask`` was called and ``tell`` has not been yet."""
        return self._pending is not None

    def ask(self, rng: np.random.Generator) -> list[tuple[tuple[float, ...], ...]]:
        """Sample this generation's action sets (as nested tuples of Python floats).

        Raises:
            DtccError: The previous population has not been told its fitness.
        """
        if self._pending is not None:
            raise DtccError("umda", "ask called twice without tell")
        size = (self.params.population, *self.shape)
        population = rng.normal(self.mean, self.std, size=size)
        if self.params.clip:
            population = np.clip(population, self.low, self.high)
        self._pending = population
        self.history.append((population.mean(axis=0).tolist(), population.std(axis=0).tolist()))
        return [tuple(tuple(row) for row in individual) for individual in population.tolist()]

    def tell(self, fitness: Sequence[float]) -> None:
        """Re-estimate the marginals from the ``selection`` best sets (ties: lower index).

        Raises:
            DtccError: No population is waiting, or the fitness count is wrong.
        """
        population = self._pending
        if population is None:
            raise DtccError("umda", "tell called without ask")
        values = np.asarray(fitness, dtype=np.float64)
        if values.shape != (population.shape[0],) or not np.all(np.isfinite(values)):
            raise DtccError("umda", f"need {population.shape[0]} finite fitness values, got "
                            f"{values.shape}")
        best = np.argsort(-values, kind="stable")[: self.params.selection]
        chosen = population[best]
        self.mean = chosen.mean(axis=0)
        self.std = chosen.std(axis=0)
        self._pending = None
        self.generation += 1

    def state(self) -> dict[str, Any]:
        """The search as plain JSON (floats round-trip exactly through ``json``).

        Raises:
            DtccError: Called between ``ask`` and ``tell`` (checkpoints come after ``tell``).
        """
        if self._pending is not None:
            raise DtccError("umda", "state is only defined between generations")
        return {"format": STATE_FORMAT, "generation": self.generation,
                "mean": self.mean.tolist(), "std": self.std.tolist(),
                "history": [{"mean": m, "std": s} for m, s in self.history]}

    @classmethod
    def from_state(cls, settings: UMDASettings, state: Mapping[str, Any]) -> UMDA:
        """Rebuild a search from :meth:`state`, checking it fits these settings.

        Raises:
            DtccError: The state is malformed or was made with another shape.
        """
        umda = cls(settings.coevo, settings.bounds)
        try:
            if state["format"] != STATE_FORMAT:
                raise ValueError(f"format {state['format']!r}")
            mean = np.array(state["mean"], dtype=np.float64)
            std = np.array(state["std"], dtype=np.float64)
            history = [(_nested(h["mean"]), _nested(h["std"])) for h in state["history"]]
            generation = int(state["generation"])
        except (KeyError, TypeError, ValueError) as exc:
            raise DtccError("umda", f"corrupted state ({exc})") from None
        if mean.shape != umda.shape or std.shape != umda.shape or len(history) != generation:
            raise DtccError("umda", f"state does not fit {umda.shape[0]} actions × "
                            f"{umda.shape[1]} components")
        umda.mean, umda.std, umda.history, umda.generation = mean, std, history, generation
        return umda


def _nested(value: Any) -> list[list[float]]:
    return [[float(v) for v in row] for row in value]
