"""The TOML configuration of a team run (``[task] kind = "team"``), validated at load time.

Same conventions as ``dtcc.config`` (whose table-to-dataclass helpers it reuses): unknown
keys and wrong types fail with the key's dotted path, and the resolved configuration is
written back into the run directory. Sections: ``[task]``, ``[grammar]``, ``[ge]`` (the GE
operators of chapter 3, ``GEParams``), ``[iql]``, ``[team]``, ``[fitness]`` (the backend),
``[test]``, ``[run]``.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final, Literal

from dtcc.config import (
    GrammarConfig,
    RunSettings,
    build_section,
    dump_sections,
    read_toml,
    task_kind,
)
from dtcc.config import fingerprint as config_fingerprint
from dtcc.errors import ConfigError
from dtcc.ge import GEParams
from dtcc.kinds.team.iql import IQLParams
from dtcc.tasks.battlefield import MAX_CYCLES
from dtcc.validate import check_choice, check_episodes, check_int

__all__ = ["BACKENDS", "TABLE_6_3", "FitnessSettings", "TaskSettings", "TeamConfig",
           "TeamSettings", "TestSettings", "dump_toml", "fingerprint", "from_dict",
           "is_team_config", "load_team_config"]

BACKENDS: Final = ("auto", "native", "pettingzoo")
"""Where a team's episodes run (``[fitness] backend``)."""


@dataclass(frozen=True)
class TaskSettings:
    """Which multi-agent environment, and how long its training episodes are."""

    kind: Literal["team"] = "team"
    """Always ``team`` here; ``dtcc evolve`` dispatches on it."""
    env: str = "battlefield"
    """A registered task (``battlefield``) or ``module:function`` of a parallel env."""
    max_cycles: int = 500
    """Steps of a training episode (the thesis: 500)."""

    def __post_init__(self) -> None:
        check_int("task.max_cycles", self.max_cycles, low=1, high=MAX_CYCLES)


@dataclass(frozen=True)
class TeamSettings:
    """How the team is evolved (thesis chapter 6.2)."""

    mode: Literal["coevolution", "single"] = "coevolution"
    """One GE population per agent (co-evolution), or one tree cloned to every agent."""
    episodes: int = 400
    """n_e, training episodes of one team evaluation; leaves learn across all of them."""
    adoption: bool = True
    """Co-evolution: copy a random population's best into the others once per generation."""

    def __post_init__(self) -> None:
        check_episodes("team.episodes", self.episodes)


@dataclass(frozen=True)
class FitnessSettings:
    """Where the episodes of the evaluations and of the test are played."""

    backend: Literal["auto", "native", "pettingzoo"] = "auto"
    """The native Battlefield engine in numba ("native"), PettingZoo's magent2 environment,
    or "auto" (native where the task has the engine and numba is installed). Both give the
    same numbers; only speed differs."""

    def __post_init__(self) -> None:
        check_choice("fitness.backend", self.backend, BACKENDS)


@dataclass(frozen=True)
class TestSettings:
    """The post-hoc test of the final team (Tables 6.5–6.6)."""

    episodes: int = 100
    """Unseen greedy test episodes (learning off)."""
    max_cycles: int = 500
    """Steps of a test episode (Table 6.5: 500, whatever training used)."""

    def __post_init__(self) -> None:
        check_episodes("test.episodes", self.episodes)
        check_int("test.max_cycles", self.max_cycles, low=1, high=MAX_CYCLES)


@dataclass(frozen=True)
class TeamConfig:
    """A whole team experiment."""

    task: TaskSettings = field(default_factory=TaskSettings)
    grammar: GrammarConfig = field(default_factory=lambda: GrammarConfig("battlefield.bnf"))
    ge: GEParams = field(default_factory=lambda: GEParams(**TABLE_6_3))
    iql: IQLParams = field(default_factory=IQLParams)
    team: TeamSettings = field(default_factory=TeamSettings)
    fitness: FitnessSettings = field(default_factory=FitnessSettings)
    test: TestSettings = field(default_factory=TestSettings)
    run: RunSettings = field(default_factory=RunSettings)
    base_dir: str = "."
    """Directory relative paths in the config resolve against (not written to TOML)."""


_SECTIONS = ("task", "grammar", "ge", "iql", "team", "fitness", "test", "run")
_IDENTITY = tuple(name for name in _SECTIONS if name != "fitness")
"""The sections of a run's identity: the backend changes speed, not numbers."""
TABLE_6_3: Final[dict[str, Any]] = {"n_p": 60, "genotype_length": 500, "codon_max": 10_000,
                                    "p_x": 0.4, "p_m": 0.8, "p_c": 0.05, "tournament": 3}
"""GE defaults of a team run (Table 6.3 and specs/battlefield.md); ``[ge]`` overrides them."""


def from_dict(data: dict[str, Any], base_dir: str = ".", source: str = "config") -> TeamConfig:
    """Build a validated ``TeamConfig`` from parsed TOML data."""
    for key in data:
        if key not in _SECTIONS:
            raise ConfigError(f"{source}: {key}", f"unknown section (known: "
                              f"{', '.join(_SECTIONS)})")
    hints = typing.get_type_hints(TeamConfig)
    tables = {**data, "ge": {**TABLE_6_3, **(data.get("ge") or {})}}
    if "grammar" not in tables:
        tables["grammar"] = {"path": "battlefield.bnf"}
    sections = {name: build_section(hints[name], tables.get(name, {}), f"{source}: {name}")
                for name in _SECTIONS}
    return TeamConfig(**sections, base_dir=base_dir)


def load_team_config(path: str | Path) -> TeamConfig:
    """Read a team TOML experiment; relative paths resolve against its directory."""
    file = Path(path)
    return from_dict(read_toml(file), base_dir=str(file.resolve().parent), source=str(file))


def is_team_config(path: str | Path) -> bool:
    """Whether a TOML file says ``[task] kind = "team"`` (False if unreadable)."""
    return task_kind(path) == "team"


def dump_toml(config: TeamConfig) -> str:
    """The resolved configuration as TOML, every default written out."""
    return dump_sections({name: getattr(config, name) for name in _SECTIONS})


def fingerprint(config: TeamConfig) -> str:
    """The identity a checkpoint records (``dtcc.config.fingerprint``), without ``[fitness]``.

    A run resumes on either backend, and runs from before the table had one keep theirs.
    """
    return config_fingerprint(config, lambda c: dump_sections(
        {name: getattr(c, name) for name in _IDENTITY}))
