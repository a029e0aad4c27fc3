"""One error type for everything a user can get wrong, so the CLI can print one clean line.

Every error carries *where* (a file:line:column, a config key, a policy field) and *what*.
The CLI prints ``dtcc: error: <where>: <what>`` and exits with status 2.
"""

from __future__ import annotations

__all__ = ["DtccError", "GrammarError", "IRError", "ConfigError", "PolicyError"]


class DtccError(Exception):
    """A user-facing error: bad input, never a bug."""

    def __init__(self, where: str, what: str) -> None:
        super().__init__(f"{where}: {what}" if where else what)
        self.where = where
        self.what = what

    def __reduce__(self) -> tuple[object, ...]:
        # Errors raised in worker processes come back pickled; subclasses reorder __init__'s
        # arguments, so rebuild from the two fields rather than from ``args``.
        return (_rebuild, (type(self), self.where, self.what))


def _rebuild(cls: type[DtccError], where: str, what: str) -> DtccError:
    error = cls.__new__(cls)
    DtccError.__init__(error, where, what)
    return error


class GrammarError(DtccError):
    """A BNF grammar file that cannot be loaded, or a genotype it cannot map."""


class IRError(DtccError):
    """Policy text that does not parse or type-check, or an IR node built with bad fields."""

    def __init__(self, what: str, where: str = "ir") -> None:
        super().__init__(where, what)


class ConfigError(DtccError):
    """An experiment configuration with an unknown key, a wrong type or a bad value."""


class PolicyError(DtccError):
    """A policy file that is not a valid ``dtcc.policy/1`` document."""
