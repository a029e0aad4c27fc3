"""The TOML configuration of a tabular run: frozen dataclasses, validated once at load time.

Same conventions as ``dtcc.config`` (whose table-to-dataclass helpers it reuses): unknown
keys and wrong types fail with the key's dotted path, relative paths resolve against the
config file's directory, and the resolved configuration is written back as TOML into the
run directory. The sections are ``[task]`` (``kind = "tabular"``), ``[grammar]``,
``[search]``, ``[fitness]``, ``[[objectives]]`` (one table per objective) and ``[run]``.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from dtcc.config import RunSettings, build_section, dump_sections, read_toml, section_lines
from dtcc.errors import ConfigError
from dtcc.kinds.tabular.objectives import Objective
from dtcc.tasks.tabular import Problem
from dtcc.validate import check_codons, check_int, check_probability

__all__ = ["FitnessSettings", "GrammarSettings", "RunSettings", "SearchSettings",
           "TabularConfig", "TaskSettings", "dump_toml", "from_dict", "load_tabular_config"]


@dataclass(frozen=True)
class TaskSettings:
    """Which table to learn from and how to split it."""

    kind: Literal["tabular"] = "tabular"
    """Always ``tabular`` here; ``dtcc evolve`` dispatches on it."""
    data: str = ""
    """The CSV file (relative to the config file)."""
    target: str = "target"
    """The target column."""
    features: tuple[str, ...] = ()
    """Feature columns in tree order; empty: every column but the target and group."""
    problem: Problem = "classification"
    """``classification`` (``action(k)`` leaves) or ``regression`` (``value(v)`` leaves)."""
    folds: int = 5
    """Number of folds k; one is the held-out test fold, the rest score the search."""
    test_fold: int = 0
    """Which fold is held out for the final test (never seen by the search)."""
    group_by: str = ""
    """A column whose equal values stay in one fold (the thesis' patients); "" for none."""
    id: str = ""
    """Dataset name in the task id ``NAME:TARGET``; "" takes the data file's stem."""

    def __post_init__(self) -> None:
        if not self.data:
            raise ConfigError("task.data", "name the CSV file")
        if self.folds < 3:
            raise ConfigError("task.folds", f"need at least 3 (one test, two or more "
                              f"training folds), got {self.folds}")
        if not 0 <= self.test_fold < self.folds:
            raise ConfigError("task.test_fold", f"must be in [0, {self.folds}), "
                              f"got {self.test_fold}")


@dataclass(frozen=True)
class GrammarSettings:
    """The grammar GE searches."""

    path: str = ""
    """A BNF file (``GE_RANGE:n_inputs``/``n_classes`` are bound to the table); "" uses
    thesis Table 7.3 adapted to the table (see ``dtcc.kinds.tabular.grammar``)."""
    max_wraps: int = 0
    """Genotype wraps allowed during mapping (the thesis uses none)."""
    ops: tuple[str, ...] = ("<", ">", "==")
    """Comparison operators of the generated grammar (Table 7.3: ``< > ==``)."""
    var_var: bool = True
    """Whether the generated grammar may compare two features (Table 7.3 does)."""

    def __post_init__(self) -> None:
        check_int("grammar.max_wraps", self.max_wraps, 0, 1000)


@dataclass(frozen=True)
class SearchSettings:
    """GE hyperparameters (thesis Table 7.4; defaults are a quick scale)."""

    n_p: int = 200
    """Population size."""
    genotype_length: int = 50
    """Fixed genotype length; it bounds the tree's size (chapter 7.2)."""
    codon_max: int = 40_000
    """Codons lie in ``[0, codon_max)``."""
    p_x: float = 0.8
    """Crossover probability per pair."""
    p_m: float = 1.0
    """Probability that an offspring is mutated."""
    p_c: float = 0.05
    """Per-codon mutation probability."""
    selection: Literal["auto", "best", "nsga2"] = "auto"
    """``best`` (best-wise, one objective), ``nsga2``, or ``auto``: best-wise for one
    objective, NSGA-II for several."""

    def __post_init__(self) -> None:
        for name, low in (("n_p", 4), ("genotype_length", 1), ("codon_max", 2)):
            check_int(f"search.{name}", getattr(self, name), low)
        check_codons("search", self.n_p, self.genotype_length)
        if self.n_p % 2:
            raise ConfigError("search.n_p", f"must be even (parents mate in pairs), got {self.n_p}")
        for name in ("p_x", "p_m", "p_c"):
            check_probability(f"search.{name}", getattr(self, name))


@dataclass(frozen=True)
class FitnessSettings:
    """How fold scores become fitness, and which objective picks ``best.policy.json``."""

    aggregate: Literal["worst", "mean"] = "worst"
    """``worst`` fold (thesis Algorithm 7) or ``mean`` over the training folds."""
    select: str = ""
    """The objective that chooses the best tree of the final front; "" is the first."""


@dataclass(frozen=True)
class TabularConfig:
    """A whole tabular experiment."""

    task: TaskSettings
    grammar: GrammarSettings = field(default_factory=GrammarSettings)
    search: SearchSettings = field(default_factory=SearchSettings)
    fitness: FitnessSettings = field(default_factory=FitnessSettings)
    objectives: tuple[Objective, ...] = (Objective("accuracy", "accuracy"),)
    run: RunSettings = field(default_factory=RunSettings)
    base_dir: str = "."
    """Directory relative paths resolve against (not written to TOML)."""

    def __post_init__(self) -> None:
        names = [o.name for o in self.objectives]
        if not names:
            raise ConfigError("objectives", "name at least one objective")
        if len(set(names)) != len(names):
            raise ConfigError("objectives", "objective names must differ")
        if self.fitness.select and self.fitness.select not in names:
            raise ConfigError("fitness.select", f"{self.fitness.select!r} is not an "
                              f"objective (objectives: {', '.join(names)})")
        if self.search.selection == "best" and len(names) > 1:
            raise ConfigError("search.selection", "best-wise selection needs exactly one "
                              "objective; use nsga2 for several")

    @property
    def select(self) -> str:
        """The objective that picks the best tree."""
        return self.fitness.select or self.objectives[0].name

    @property
    def data_path(self) -> Path:
        """The CSV file, resolved against the config's directory."""
        return Path(self.base_dir) / self.task.data

    @property
    def multi_objective(self) -> bool:
        """Whether the search uses NSGA-II."""
        if self.search.selection == "auto":
            return len(self.objectives) > 1
        return self.search.selection == "nsga2"


_SECTIONS = ("task", "grammar", "search", "fitness", "objectives", "run")


def from_dict(data: dict[str, Any], base_dir: str = ".", source: str = "config") -> TabularConfig:
    """Build a validated ``TabularConfig`` from parsed TOML data."""
    for key in data:
        if key not in _SECTIONS:
            known = ", ".join(_SECTIONS)
            raise ConfigError(f"{source}: {key}", f"unknown section (known: {known})")
    hints = typing.get_type_hints(TabularConfig)
    if "task" not in data:
        raise ConfigError(f"{source}: task", "missing section (kind = \"tabular\", data, target)")
    sections = {name: build_section(hints[name], data.get(name, {}), f"{source}: {name}")
                for name in _SECTIONS if name != "objectives"}
    raw = data.get("objectives", [{"name": "accuracy", "metric": "accuracy"}])
    if not isinstance(raw, list):
        raise ConfigError(f"{source}: objectives", "expected [[objectives]] tables")
    objectives = tuple(build_section(Objective, table, f"{source}: objectives[{i}]")
                       for i, table in enumerate(raw))
    return TabularConfig(**sections, objectives=objectives, base_dir=base_dir)


def load_tabular_config(path: str | Path) -> TabularConfig:
    """Read a tabular TOML experiment; relative paths resolve against its directory.

    Raises:
        ConfigError: unreadable file, invalid TOML, unknown key, wrong type or bad value.
    """
    file = Path(path)
    return from_dict(read_toml(file), base_dir=str(file.resolve().parent), source=str(file))


def dump_toml(config: TabularConfig, absolute_data: bool = True) -> str:
    """The resolved configuration as TOML, every default written out.

    With ``absolute_data`` the data and grammar paths are written resolved, so the run
    directory's copy still finds them (and resuming from it matches the checkpoint).
    """
    task, grammar = config.task, config.grammar
    if absolute_data:
        task = dataclasses.replace(task, data=str(config.data_path.resolve()))
        local = Path(config.base_dir) / grammar.path
        if grammar.path and local.is_file():
            grammar = dataclasses.replace(grammar, path=str(local.resolve()))
    sections = {"task": task, "grammar": grammar, "search": config.search,
                "fitness": config.fitness, "run": config.run}
    lines = [dump_sections(sections)]
    for objective in config.objectives:
        lines += ["[[objectives]]", *section_lines(objective), ""]
    return "\n".join(lines)
