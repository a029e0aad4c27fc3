"""Parameters of the co-evolution (thesis Table 4.2 and chapter 4.3.3), the ``[coevo]`` table."""

from __future__ import annotations

from dataclasses import dataclass

from dtcc.errors import ConfigError
from dtcc.validate import check_int, check_number

__all__ = ["MAX_COEVO", "CoevoParams"]

MAX_COEVO = 100_000
"""Largest action-set population, slot count or pair count: 500 times Table 4.2's
settings. Every pair of a generation is a job held at once, and every set a row of an
array, so a typo of a few digits would ask for gigabytes before the first evaluation."""


@dataclass(frozen=True, slots=True)
class CoevoParams:
    """How action sets are evolved and paired with trees; defaults are Table 4.2's."""

    n_actions: int = 8
    """n_a, the slots of an action set (each a row of the task's s_a action components)."""
    population: int = 100
    """UMDA_c^G population: action sets sampled per generation."""
    selection: int = 10
    """UMDA_c^G selection size k: the best sets the next distribution is estimated from."""
    init_mean: float = 0.0
    """Mean of the initial normal distribution of every action component (N(0, 1))."""
    init_std: float = 1.0
    """Standard deviation of the initial normal distribution of every component."""
    n_pairs: int = 200
    """n_pairs: random (tree, action set) pairs per generation before the extra pairs that
    give every individual at least one (Algorithm 4)."""
    clip: bool = False
    """Clip sampled sets to the action bounds before use and re-estimation (dtcc's variant);
    false = UMDA_c^G as in chapter 4.2.2: raw samples, the environment clips what it gets."""

    def __post_init__(self) -> None:
        for name in ("n_actions", "population", "selection", "n_pairs"):
            check_int(f"coevo.{name}", getattr(self, name), low=1, high=MAX_COEVO)
        if self.selection > self.population:
            raise ConfigError("coevo.selection", f"must be <= coevo.population "
                              f"({self.population}), got {self.selection}")
        check_number("coevo.init_mean", self.init_mean)
        check_number("coevo.init_std", self.init_std, low=0.0)
        if not isinstance(self.clip, bool):
            raise ConfigError("coevo.clip", f"must be true or false, got {self.clip!r}")
