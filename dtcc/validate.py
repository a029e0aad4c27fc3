"""Value checks shared by every configuration and parameter dataclass.

One place decides what "an integer >= 1" or "a probability" means and how the error reads,
so a config key, a CLI option and a parameter object reject the same value with the same
line. Each check raises the given error type (``ConfigError`` by default) naming ``where``.
It sits at the bottom of the package: it imports nothing of dtcc but the error types.
"""

from __future__ import annotations

import math
from collections.abc import Collection

from dtcc.errors import ConfigError, DtccError

__all__ = ["MAX_CODONS", "MAX_EPISODES", "check_choice", "check_codons", "check_episodes",
           "check_int", "check_number", "check_probability"]

_MAX_INT = 2**62
"""No setting needs a larger integer; anything bigger is a typo or an attack on memory."""

MAX_CODONS = 2**26
"""Codons in one population (``n_p × genotype_length``): 64 Mi, 512 MiB as int64, about a
thousand times the thesis' largest setting; the search holds a few such arrays at once."""

MAX_EPISODES = 100_000
"""Episodes one evaluation or test plays: a thousand times the thesis' 100 test episodes.
Every episode's seed and figures are kept until the end (a team's are about 1 kB), so a
typo of a few more digits would ask for gigabytes before the first episode."""


def check_int(where: str, value: object, low: int | None = None, high: int | None = None,
              error: type[DtccError] = ConfigError) -> int:
    """``value`` as an int in ``[low, high]`` (booleans are not integers)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise error(where, f"must be an integer, got {value!r}")
    top = _MAX_INT if high is None else high
    if low is not None and value < low:
        bound = f"in [{low}, {high}]" if high is not None else f">= {low}"
        raise error(where, f"must be {bound}, got {_short(value)}")
    if value > top:
        bound = f"in [{low}, {top}]" if low is not None else f"<= {top}"
        raise error(where, f"must be {bound}, got {_short(value)}")
    return value


def check_number(where: str, value: object, low: float | None = None,
                 high: float | None = None, error: type[DtccError] = ConfigError) -> float:
    """``value`` as a finite float in ``[low, high]`` (NaN and infinities are refused)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise error(where, f"must be a number, got {value!r}")
    try:
        number = float(value)
    except OverflowError:
        raise error(where, f"must be a finite number, got {_short(value)}") from None
    if not math.isfinite(number):
        raise error(where, f"must be a finite number, got {value!r}")
    if (low is not None and number < low) or (high is not None and number > high):
        if low is not None and high is not None:
            bound = f"in [{low}, {high}]"
        else:
            bound = f">= {low}" if low is not None else f"<= {high}"
        raise error(where, f"must be {bound}, got {value!r}")
    return number


def check_probability(where: str, value: object,
                      error: type[DtccError] = ConfigError) -> float:
    """``value`` as a probability in ``[0, 1]``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise error(where, f"must be a number, got {value!r}")
    if not 0.0 <= float(value) <= 1.0:  # also refuses NaN
        raise error(where, f"must be a probability in [0, 1], got {value!r}")
    return float(value)


def check_choice(where: str, value: object, known: Collection[str],
                 error: type[DtccError] = ConfigError) -> str:
    """``value`` as one of the ``known`` names (the error lists them)."""
    if not isinstance(value, str) or value not in known:
        names = ", ".join(sorted(known))
        raise error(where, f"must be one of {names}; got {value!r}")
    return value


def _short(value: int | float) -> str:
    """A number for an error line: huge integers are summarised, not printed whole."""
    if isinstance(value, int) and value.bit_length() > 64:
        if value.bit_length() < 13_000:  # str() of larger ints is refused by CPython
            return f"an integer of {len(str(abs(value)))} digits"
        return f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"
    return repr(value)


def check_codons(section: str, n_p: int, genotype_length: int,
                 error: type[DtccError] = ConfigError) -> None:
    """One line when a population of ``n_p`` genotypes would exceed :data:`MAX_CODONS`."""
    total = n_p * genotype_length
    if total > MAX_CODONS:
        raise error(f"{section}.n_p, {section}.genotype_length",
                    f"{_short(n_p)} genotypes of {_short(genotype_length)} codons is "
                    f"{total:.3g} codons ({8 * total / 2**30:.3g} GiB); the limit is "
                    f"{MAX_CODONS} codons per population (512 MiB)")


def check_episodes(where: str, value: object, error: type[DtccError] = ConfigError) -> int:
    """``value`` as a number of episodes: at least 1, at most :data:`MAX_EPISODES`."""
    episodes = check_int(where, value, low=1, error=error)
    if episodes > MAX_EPISODES:
        raise error(where, f"{_short(episodes)} episodes; the limit is {MAX_EPISODES} (every "
                           "episode's seed and figures are kept until the end)")
    return episodes
