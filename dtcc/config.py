"""Experiment configuration: TOML → frozen, validated dataclasses, once, at load time.

Each layer owns the dataclass of its parameters (``GEParams`` in ``dtcc.ge``, ``QParams`` in
``dtcc.rl``); this module only maps TOML tables onto them, rejecting unknown keys and wrong
types with the key's dotted path, and writes the resolved configuration back as TOML so a
run directory records exactly what ran.

The ``[coevo]`` table (``CoevoParams``, chapter 4) is optional and stays ``None`` when absent,
so discrete runs write exactly the TOML (and checkpoint fingerprint) they always did; the
co-evolution loop fills in its defaults before it starts.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final, Literal

from dtcc.errors import ConfigError
from dtcc.ge import GEParams
from dtcc.rl import QParams
from dtcc.rl.coevo_params import CoevoParams
from dtcc.validate import check_choice, check_episodes, check_int, check_number

__all__ = [
    "CoevoParams",
    "FitnessConfig",
    "GrammarConfig",
    "MAX_WORKERS_PER_CORE",
    "RunConfig",
    "RunSettings",
    "TaskConfig",
    "TestConfig",
    "check_workers",
    "dump_toml",
    "from_dict",
    "load",
    "read_toml",
    "task_kind",
    "usable_cores",
]


@dataclass(frozen=True)
class TaskConfig:
    """Which environment to learn in."""

    env: str = "CartPole-v1"
    """A gymnasium id (``CartPole-v1``) or an entry point (``my_module:MyEnv-v0``)."""
    features: Literal["identity", "minmax"] = "identity"
    """Feature stage between observations and the tree (the oblique grammars use minmax)."""


@dataclass(frozen=True)
class GrammarConfig:
    """The BNF grammar whose language GE searches."""

    path: str = "cartpole_orthogonal.bnf"
    """A file path (relative to the config file), else the name of a shipped grammar."""
    max_wraps: int = 0
    """Genotype wraps allowed during mapping (the thesis uses none)."""

    def __post_init__(self) -> None:
        check_int("grammar.max_wraps", self.max_wraps, low=0)


@dataclass(frozen=True)
class FitnessConfig:
    """How a tree is scored during the search (thesis Algorithm 3)."""

    episodes: int = 10
    """Training episodes n_e per evaluation, learning on; the fitness is their mean return."""
    early_stopping: int = 0
    """Δ_e: compare means of consecutive windows of this many episodes and stop when the
    newer is lower (chapter 3.2, LunarLander); 0 disables it."""
    early_stopping_score: Literal["all", "window"] = "all"
    """With early stopping, the fitness: mean of all episodes (Algorithm 3) or last window."""
    backend: Literal["auto", "native", "gymnasium"] = "auto"
    """Where episodes run: numba kernels ("native"), gymnasium's environments, or "auto"
    (native where the task has a kernel). Both give the same numbers; only speed differs."""
    episode_seeds: Literal["fresh", "fixed"] = "fresh"
    """Training episodes' reset seeds: drawn anew for every evaluation ("fresh"), or the
    same n_e for every evaluation of the run, episode i's from the run seed and i only
    ("fixed": the thesis code's ``e.seed(i)``, every tree scored on the same starts)."""
    exploration_seeds: Literal["fresh", "fixed"] = "fresh"
    """The Q-learning stream (initial Q-values, ε-greedy draws): per evaluation ("fresh"),
    or the same for every evaluation ("fixed": the thesis code re-seeds ``random`` and
    ``np.random`` with the run seed at each fitness call)."""

    def __post_init__(self) -> None:
        check_episodes("fitness.episodes", self.episodes)
        check_int("fitness.early_stopping", self.early_stopping, low=0)
        check_choice("fitness.early_stopping_score", self.early_stopping_score,
                     ("all", "window"))
        check_choice("fitness.backend", self.backend, ("auto", "native", "gymnasium"))
        check_choice("fitness.episode_seeds", self.episode_seeds, ("fresh", "fixed"))
        check_choice("fitness.exploration_seeds", self.exploration_seeds, ("fresh", "fixed"))


@dataclass(frozen=True)
class TestConfig:
    """How the best tree is tested after the search."""

    episodes: int = 100
    """Greedy test episodes, learning off, on seeds disjoint from the training seeds."""
    noise: float = 0.0
    """Standard deviation of Gaussian noise added to every observation (Figures 3.13–3.15)."""

    def __post_init__(self) -> None:
        check_episodes("test.episodes", self.episodes)
        check_number("test.noise", self.noise, low=0.0)


MAX_WORKERS_PER_CORE: Final = 4
"""``[run] workers`` may be at most this many times the cores this process may use: more
processes than that only queue for the same cores (and each holds its own environments)."""


@dataclass(frozen=True)
class RunSettings:
    """Seed, parallelism and output of a run."""

    seed: int = 0
    """The one seed every random draw descends from."""
    generations: int = 100
    """n_g: offspring generations after the initial population."""
    workers: int = 1
    """Worker processes for fitness evaluation (1 = in this process)."""
    out: str = "runs/run"
    """Run directory (relative to the current directory)."""
    scheduler: str | None = None
    """Dask scheduler for the evaluations (``tcp://HOST:PORT``, or ``local``: a cluster of
    ``workers`` processes here), read by ``dtcc evolve``; None = no Dask. Not part of a run's
    identity: the same run may resume on another scheduler or none."""

    def __post_init__(self) -> None:
        check_int("run.seed", self.seed, low=0)
        check_int("run.generations", self.generations, low=0)
        check_int("run.workers", self.workers, low=1)
        if self.scheduler is not None and self.scheduler != "local" \
                and "://" not in self.scheduler:
            raise ConfigError("run.scheduler", f'expected "local" or an address such as '
                              f'"tcp://HOST:8786", got {self.scheduler!r}')
        if self.scheduler is None or self.scheduler == "local":  # processes on this machine
            check_workers(self.workers)


def usable_cores() -> int:
    """The cores this process may run on (its affinity mask where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(len(os.sched_getaffinity(0)), 1)
    return os.cpu_count() or 1


def check_workers(workers: int, where: str = "run.workers") -> int:
    """``workers`` local processes, at most :data:`MAX_WORKERS_PER_CORE` per usable core."""
    cores = usable_cores()
    limit = MAX_WORKERS_PER_CORE * cores
    if workers > limit:
        raise ConfigError(where, f"{workers} worker processes is more than the limit of "
                          f"{limit} ({MAX_WORKERS_PER_CORE} per core, {cores} cores here); "
                          "more would only queue for the same cores")
    return workers


@dataclass(frozen=True)
class RunConfig:
    """A whole experiment."""

    task: TaskConfig = field(default_factory=TaskConfig)
    grammar: GrammarConfig = field(default_factory=GrammarConfig)
    ge: GEParams = field(default_factory=GEParams)
    qlearning: QParams = field(default_factory=QParams)
    fitness: FitnessConfig = field(default_factory=FitnessConfig)
    test: TestConfig = field(default_factory=TestConfig)
    run: RunSettings = field(default_factory=RunSettings)
    coevo: CoevoParams | None = None
    """Co-evolution of action sets (continuous tasks only); ``None`` = not given."""
    base_dir: str = "."
    """Directory relative paths in the config are resolved against (not written to TOML)."""


_SECTIONS = ("task", "grammar", "ge", "qlearning", "fitness", "test", "run")
_OPTIONAL = {"coevo": CoevoParams}
"""Sections that are ``None`` unless the TOML has them."""


def _describe(tp: Any) -> str:
    """What a value of type ``tp`` is, in a config author's words ("a number or 'auto'")."""
    origin = typing.get_origin(tp)
    if origin is Literal:
        return " or ".join(repr(a) for a in typing.get_args(tp))
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_describe(a) for a in typing.get_args(tp) if a is not type(None))
    names = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}
    if tp in names:
        return names[tp]
    return "a list" if origin is tuple else getattr(tp, "__name__", str(tp))


def _coerce(value: Any, tp: Any, where: str) -> Any:
    origin = typing.get_origin(tp)
    if origin is Literal:
        if value not in typing.get_args(tp):
            allowed = ", ".join(repr(a) for a in typing.get_args(tp))
            raise ConfigError(where, f"must be one of {allowed}, got {value!r}")
        return value
    if origin in (typing.Union, types.UnionType):
        for option in typing.get_args(tp):
            try:
                return _coerce(value, option, where)
            except ConfigError:
                continue
        raise ConfigError(where, f"expected {_describe(tp)}, got {value!r}")
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, list | tuple):
            raise ConfigError(where, f"expected a list, got {value!r}")
        inner = args[0] if args and (len(args) == 2 and args[1] is Ellipsis) else None
        if inner is None and len(args) != len(value):
            raise ConfigError(where, f"expected {len(args)} items, got {len(value)}")
        kinds = [inner] * len(value) if inner is not None else list(args)
        pairs = enumerate(zip(value, kinds, strict=True))
        return tuple(_coerce(v, k, f"{where}[{i}]") for i, (v, k) in pairs)
    return _coerce_scalar(value, tp, where)


def _coerce_scalar(value: Any, tp: Any, where: str) -> Any:
    if tp is type(None):
        if value is not None:
            raise ConfigError(where, f"expected nothing, got {value!r}")
        return None
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(where, f"expected true or false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(where, f"expected an integer, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(where, f"expected a number, got {value!r}")
        if not math.isfinite(value):
            raise ConfigError(where, f"must be finite, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(where, f"expected a string, got {value!r}")
        return value
    raise ConfigError(where, f"unsupported field type {_describe(tp)}")


def _build(cls: type[Any], table: Any, where: str) -> Any:
    if not isinstance(table, dict):
        raise ConfigError(where, f"expected a table, got {table!r}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls) if f.init}
    for key in table:
        if key not in names:
            known = ", ".join(sorted(names))
            raise ConfigError(f"{where}.{key}", f"unknown key (known: {known})")
    values = {k: _coerce(v, hints[k], f"{where}.{k}") for k, v in table.items()}
    source = where.rpartition(": ")[0]
    try:
        return cls(**values)
    except ConfigError as exc:  # a range check names its key; say which file it is in too
        if not source or exc.where.startswith(f"{source}: "):
            raise
        raise ConfigError(f"{source}: {exc.where}", exc.what) from None
    except (TypeError, ValueError) as exc:
        raise ConfigError(where, str(exc)) from exc


def from_dict(data: dict[str, Any], base_dir: str = ".", source: str = "config") -> RunConfig:
    """Build a validated ``RunConfig`` from parsed TOML data."""
    for key in data:
        if key not in _SECTIONS and key not in _OPTIONAL:
            known = ", ".join((*_SECTIONS, *_OPTIONAL))
            raise ConfigError(f"{source}: {key}", f"unknown section (known: {known})")
    hints = typing.get_type_hints(RunConfig)
    sections = {
        name: _build(hints[name], data.get(name, {}), f"{source}: {name}") for name in _SECTIONS
    }
    optional = {name: _build(cls, data[name], f"{source}: {name}")
                for name, cls in _OPTIONAL.items() if name in data}
    return RunConfig(**sections, **optional, base_dir=base_dir)


def read_toml(path: str | Path) -> dict[str, Any]:
    """The parsed TOML of an experiment file; one clear error if unreadable or invalid."""
    file = Path(path)
    try:
        return tomllib.loads(file.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(str(file), f"cannot read ({exc.strerror})") from exc
    except UnicodeDecodeError as exc:  # TOML is UTF-8 by definition
        raise ConfigError(str(file), f"not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at "
                                     f"offset {exc.start}); save it as UTF-8") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(str(file), f"not valid TOML ({exc})") from exc


def load(path: str | Path) -> RunConfig:
    """Read a TOML experiment file; relative paths in it resolve against its directory.

    The file must name its environment (``[task] env``): every other setting has a
    documented default, but an empty or mistyped file silently running a full default
    CartPole search would mislead, so it is refused instead.
    """
    file = Path(path)
    data = read_toml(file)
    task = data.get("task")
    if not isinstance(task, dict) or "env" not in task:
        raise ConfigError(f"{file}: task.env", 'missing; a config names the environment it '
                          'learns in, e.g. [task] env = "CartPole-v1"')
    return from_dict(data, base_dir=str(file.resolve().parent), source=str(file))


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} to TOML")


def _toml_string(text: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters escaped."""
    out = []
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def dump_sections(sections: dict[str, Any]) -> str:
    """Dataclass sections as TOML tables, every set field written (None fields are not).

    Every kind's ``config.toml`` and fingerprint are written by this one function.
    """
    lines: list[str] = []
    for name, section in sections.items():
        if section is not None:
            lines += [f"[{name}]", *section_lines(section), ""]
    return "\n".join(lines)


def section_lines(section: Any) -> list[str]:
    """A dataclass's set fields as ``key = value`` TOML lines."""
    return [f"{f.name} = {_toml_value(getattr(section, f.name))}"
            for f in dataclasses.fields(section)
            if f.init and getattr(section, f.name) is not None]


def dump_toml(config: RunConfig) -> str:
    """The resolved configuration as TOML (every field, defaults included)."""
    return dump_sections({name: getattr(config, name) for name in (*_SECTIONS, *_OPTIONAL)})


RESUMABLE: Final = {"workers": 1, "generations": 0, "out": "", "scheduler": None}
"""``[run]`` settings a run may change on resume: how many workers, how long, where, and
which scheduler; they are left out of its identity."""


def fingerprint(config: Any, dump: Callable[[Any], str], **sections: Any) -> str:
    """A config's identity, as every kind's checkpoint records it.

    ``dump`` of the config with ``RESUMABLE`` fixed in its ``[run]``, and any other section
    replaced by ``sections`` (such as a backend that gives the same numbers either way).
    """
    run = dataclasses.replace(config.run, **RESUMABLE)
    return dump(dataclasses.replace(config, run=run, **sections))


build_section = _build
"""A validated dataclass from a TOML table (errors name ``where`` and the key)."""
toml_value = _toml_value
"""A Python value as TOML text."""


def task_kind(path: str | Path) -> str | None:
    """A TOML file's ``[task] kind`` (``"tabular"``, ``"team"``, ``"vision"``...), or None.

    None also for a file that cannot be read or parsed: the commands use this only to pick
    a loader, and the loader then reports what is wrong with the file.
    """
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return None
    task = data.get("task")
    kind = task.get("kind") if isinstance(task, dict) else None
    return kind if isinstance(kind, str) else None
