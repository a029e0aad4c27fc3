"""The command line's ``[run]`` overrides, applied the same way for every kind."""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any

from dtcc.config import RunSettings
from dtcc.errors import ConfigError

if TYPE_CHECKING:
    from dtcc.kinds.registry import RunRequest

__all__ = ["overridden"]


def overridden(run: RunSettings, request: RunRequest) -> RunSettings:
    """``run`` with ``--out --seed --workers --generations`` applied (None: keep the TOML's).

    An invalid value is reported under its flag's name, not its TOML key.
    """
    flags = (("out", request.out), ("seed", request.seed), ("workers", request.workers),
             ("generations", request.generations))
    given: dict[str, Any] = {key: value for key, value in flags if value is not None}
    try:
        return replace(run, **given)
    except ConfigError as exc:
        raise ConfigError(f"--{exc.where.removeprefix('run.')}", exc.what) from None
