"""The TOML configuration of a vision-pipeline run (``[task] kind = "vision"``).

Same conventions as ``dtcc.config``: frozen dataclasses, unknown keys and wrong types fail
with the key's dotted path and the file, every value is range-checked once here, and the
resolved configuration (every default written out) goes into the run directory. Sections:
``[task]``, ``[vision]`` (CMA-ES over the kernels), ``[tree]`` (typed GP), ``[fitness]``
(episodes and pairing), ``[clustering]`` (DBSCAN evaluation skipping), ``[test]``, ``[run]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

from dtcc.config import RunSettings, build_section, dump_sections, read_toml, task_kind
from dtcc.errors import ConfigError
from dtcc.tasks.atari import atari_task
from dtcc.validate import check_choice, check_int, check_number

__all__ = ["ClusterSettings", "FitnessSettings", "RunSettings", "TaskSettings",
           "TestSettings", "TreeSettings", "VisionConfig", "VisionSettings", "dump_toml",
           "is_vision_config", "load_vision_config"]


@dataclass(frozen=True)
class TaskSettings:
    """Which Atari game, and the step cap of an evolution episode."""

    kind: Literal["vision"] = "vision"
    """Always ``vision`` here; ``dtcc evolve`` dispatches on it."""
    env: str = "PongNoFrameskip-v4"
    """A chapter-5 id (``dtcc.tasks.atari.ATARI_TASKS``)."""
    max_steps: int = 0
    """Steps per evolution episode; 0 takes the task's cap (Bowling 5000, else none)."""

    def __post_init__(self) -> None:
        check_choice("task.kind", self.kind, ("vision",))
        atari_task(self.env)
        check_int("task.max_steps", self.max_steps, 0, 10 ** 6)


@dataclass(frozen=True)
class VisionSettings:
    """The vision module and its CMA-ES (Table 5.1)."""

    kernels: int = 2
    """k kernels of 5 x 5 x 3."""
    population: int = 50
    """CMA-ES lambda."""
    sigma: float = 0.1
    """Initial step size (the mean starts at 0)."""

    def __post_init__(self) -> None:
        check_int("vision.kernels", self.kernels, 1, 8)
        check_int("vision.population", self.population, 2, 10_000)
        check_number("vision.sigma", self.sigma, 1e-6, 8.0)


@dataclass(frozen=True)
class TreeSettings:
    """The decision module's typed GP (Table 5.1)."""

    population: int = 50
    max_depth: int = 4
    condition_depth: int = 2
    tournament: int = 10
    elites: int = 1

    def __post_init__(self) -> None:
        check_int("tree.population", self.population, 2, 10_000)
        check_int("tree.max_depth", self.max_depth, 1, 12)
        check_int("tree.condition_depth", self.condition_depth, 1, 6)
        check_int("tree.tournament", self.tournament, 1, self.population)
        check_int("tree.elites", self.elites, 0, self.population - 1)


@dataclass(frozen=True)
class FitnessSettings:
    """How pairs are formed and scored."""

    episodes: int = 3
    """Episodes per pair (n_e)."""
    pairing: Literal["all", "random"] = "all"
    """``all``: every kernel set meets every tree (the thesis); ``random``: ``pairings``
    random permutations pair them (the authors' later code), for small budgets."""
    pairings: int = 2

    def __post_init__(self) -> None:
        check_int("fitness.episodes", self.episodes, 1, 1000)
        check_choice("fitness.pairing", self.pairing, ("all", "random"))
        check_int("fitness.pairings", self.pairings, 1, 1000)


@dataclass(frozen=True)
class ClusterSettings:
    """DBSCAN behaviour clustering that skips evaluations (section 5.2.3)."""

    enabled: bool = True
    eps_vision: float = 150.0
    """eps_0 for the kernels' coordinate behaviours (Euclidean, pixels)."""
    eps_tree: float = 4.5
    """eps_0 for the trees' one-hot action behaviours (sqrt(2) per differing sample)."""
    gamma: float = 0.98
    """eps_g = eps_0 * gamma**g."""
    min_samples: int = 2
    vision_samples: int = 100
    tree_samples: int = 100
    record_steps: int = 2000
    """Steps of the random-action episode the vision samples are drawn from (at most)."""

    def __post_init__(self) -> None:
        check_int("clustering.record_steps", self.record_steps, 1, 10 ** 6)
        check_number("clustering.eps_vision", self.eps_vision, 1e-9)
        check_number("clustering.eps_tree", self.eps_tree, 1e-9)
        check_number("clustering.gamma", self.gamma, 0.0, 1.0)
        check_int("clustering.min_samples", self.min_samples, 1, 10_000)
        check_int("clustering.vision_samples", self.vision_samples, 1, 100_000)
        check_int("clustering.tree_samples", self.tree_samples, 1, 100_000)


@dataclass(frozen=True)
class TestSettings:
    """The final test of the best pipeline."""

    episodes: int = 100
    max_steps: int = 0
    """0: full episodes (the game's own end, 108 000 frames at most)."""

    def __post_init__(self) -> None:
        check_int("test.episodes", self.episodes, 1, 100_000)
        check_int("test.max_steps", self.max_steps, 0, 10 ** 6)


@dataclass(frozen=True)
class VisionConfig:
    """A whole vision-pipeline experiment."""

    task: TaskSettings = field(default_factory=TaskSettings)
    vision: VisionSettings = field(default_factory=VisionSettings)
    tree: TreeSettings = field(default_factory=TreeSettings)
    fitness: FitnessSettings = field(default_factory=FitnessSettings)
    clustering: ClusterSettings = field(default_factory=ClusterSettings)
    test: TestSettings = field(default_factory=TestSettings)
    run: RunSettings = field(default_factory=RunSettings)

    @property
    def train_cap(self) -> int | None:
        """Step cap of evolution episodes."""
        return self.task.max_steps or atari_task(self.task.env).train_cap


_CLASSES: dict[str, type[Any]] = {
    "task": TaskSettings, "vision": VisionSettings, "tree": TreeSettings,
    "fitness": FitnessSettings, "clustering": ClusterSettings, "test": TestSettings,
    "run": RunSettings}
_SECTIONS = tuple(_CLASSES)


def is_vision_config(path: str | Path) -> bool:
    """Whether a TOML file says ``[task] kind = "vision"`` (False if unreadable)."""
    return task_kind(path) == "vision"


def from_dict(data: dict[str, Any], source: str = "config") -> VisionConfig:
    """A validated configuration from parsed TOML (errors name ``source`` and the key)."""
    for key in data:
        if key not in _SECTIONS:
            raise ConfigError(f"{source}: {key}", f"unknown section (known: "
                                                  f"{', '.join(_SECTIONS)})")
    parts = {name: build_section(cls, data.get(name, {}), f"{source}: {name}")
             for name, cls in _CLASSES.items()}
    return VisionConfig(**parts)


def load_vision_config(path: str | Path, overrides: dict[str, Any] | None = None
                       ) -> VisionConfig:
    """Read a TOML file and apply ``[run]`` overrides (None values are ignored)."""
    config = from_dict(read_toml(path), str(path))
    run = {k: v for k, v in (overrides or {}).items() if v is not None}
    if run:
        try:
            config = replace(config, run=replace(config.run, **run))
        except ConfigError as exc:
            raise ConfigError(f"--{exc.where.removeprefix('run.')}", exc.what) from None
    return config


def dump_toml(config: VisionConfig) -> str:
    """The resolved configuration as TOML (every field, defaults included)."""
    return dump_sections({name: getattr(config, name) for name in _SECTIONS})
