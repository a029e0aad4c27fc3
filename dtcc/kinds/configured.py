"""A kind's config as a run takes it: loaded, with the command line's overrides, ready to run.

Every kind applies ``--out --seed --workers --generations`` to its shared ``[run]`` table
the same way, and keeps ``scheduler`` out of the config it records (where the evaluations
run is not part of a run's identity); the kinds' configured runs share this base.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Generic, Protocol, TypeVar

from dtcc.config import RunSettings
from dtcc.errors import ConfigError

if TYPE_CHECKING:
    from dtcc.kinds.registry import RunRequest

__all__ = ["Configured", "configure_toml", "overridden"]


class _HasRun(Protocol):
    @property
    def run(self) -> RunSettings: ...


C = TypeVar("C", bound=_HasRun)


@dataclass(frozen=True)
class Configured(Generic[C]):
    """A kind's resolved config and the scheduler kept out of it."""

    config: C
    scheduler: str | None

    @property
    def run(self) -> RunSettings:
        """The shared ``[run]`` settings."""
        return self.config.run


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


def configure_toml(request: RunRequest, load: Callable[[Path], C],
                   kind: str) -> tuple[C, str | None]:
    """A kind's TOML with the overrides applied, and its scheduler taken out of it."""
    if request.config is None:
        raise ConfigError("dtcc evolve", f"a {kind} run needs its CONFIG.toml")
    config = load(request.config)
    run = overridden(config.run, request)  # type: ignore[arg-type]
    return replace(config, run=replace(run, scheduler=None)), run.scheduler  # type: ignore[type-var]
