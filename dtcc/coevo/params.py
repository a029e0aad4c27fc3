"""Parameters of the co-evolution (thesis Table 4.2 and chapter 4.3.3), the ``[coevo]`` table."""

from __future__ import annotations

import math
from dataclasses import dataclass

from dtcc.errors import ConfigError

__all__ = ["CoevoParams"]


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

    def __post_init__(self) -> None:
        for name, low in (("n_actions", 1), ("population", 1), ("selection", 1),
                          ("n_pairs", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ConfigError(f"coevo.{name}", f"must be an integer >= {low}, got {value!r}")
        if self.selection > self.population:
            raise ConfigError("coevo.selection", f"must be <= coevo.population "
                              f"({self.population}), got {self.selection}")
        if not math.isfinite(self.init_mean):
            raise ConfigError("coevo.init_mean", f"must be finite, got {self.init_mean}")
        if not (math.isfinite(self.init_std) and self.init_std >= 0.0):
            raise ConfigError("coevo.init_std", f"must be finite and >= 0, got {self.init_std}")
