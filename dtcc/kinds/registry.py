"""The one place every command finds a run kind: from a config, or from an artefact.

A run kind is a package ``dtcc.kinds.<name>`` whose ``kind`` module holds ``KIND``, an
object of the :class:`RunKind` shape. Commands never name a kind: ``dtcc evolve`` asks
:func:`kind_for_config`, and ``test``/``compile``/``simplify``/``inspect``/``verify``/
``explain`` ask :func:`kind_for_artifact`. A new kind is a new package: the registry finds
it by its ``kind`` module. The ``kind`` modules import little at module level (the heavy
parts of a kind load when its methods run), so finding a kind costs a CartPole run nothing
of the others.

A gymnasium config has no ``[task] kind``; it is the discrete kind or, for a task with
continuous actions, the chapter-4 co-evolution, decided here from the task's action space.
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from dtcc.errors import ConfigError, DtccError

if TYPE_CHECKING:
    from rich.console import Console

    from dtcc.config import RunSettings
    from dtcc.run import Reporter, RunDir, RunOutcome

__all__ = ["KINDS", "Artifact", "ConfiguredRun", "RunKind", "RunRequest", "SimplifyRequest",
           "TestRequest", "evolve", "get_kind", "kind_for_artifact", "kind_for_config",
           "read_artifact", "review_policy", "section",
           "single_policy"]

def _discover() -> tuple[str, ...]:
    """The packages under ``dtcc/kinds/`` that register a kind (have a ``kind`` module)."""
    root = Path(__file__).resolve().parent
    return tuple(sorted(p.parent.name for p in root.glob("*/kind.py")))


KINDS = _discover()
"""Every registered kind: a package ``dtcc.kinds.<name>`` with a ``kind`` module."""

_GYMNASIUM = ("discrete", "continuous")
"""The kinds a config without ``[task] kind`` (a gymnasium task) may be; any other kind is
named by its ``[task] kind``."""


@dataclass(frozen=True)
class RunRequest:
    """What ``dtcc evolve`` was asked: the config and the overrides every kind takes."""

    config: Path | None
    out: str | None = None
    seed: int | None = None
    workers: int | None = None
    generations: int | None = None
    resume: bool = False
    force: bool = False
    quiet: bool = False
    scheduler: str | None = None
    command: str = "dtcc evolve"
    grammar: str | None = None
    """Discrete and continuous runs only (a grammar file without a config)."""
    env: str | None = None
    """Discrete and continuous runs only (a gymnasium id without a config)."""
    population: int | None = None
    """Discrete and continuous runs only (n_p)."""

    def refuse_gymnasium_flags(self, kind: str) -> None:
        """One line when a flag that only gymnasium runs take was given to another kind."""
        given = [flag for flag, value in (("--grammar", self.grammar), ("--env", self.env),
                                          ("--population", self.population))
                 if value is not None]
        if given:
            raise ConfigError("dtcc evolve", f"{', '.join(given)} {_apply(given)} to {kind} "
                              "configs (set them in the TOML)")


def _apply(given: list[str]) -> str:
    return "does not apply" if len(given) == 1 else "do not apply"


class ConfiguredRun(Protocol):
    """A kind's resolved config, ready to run: where it goes and how it runs and ends."""

    @property
    def run(self) -> RunSettings:
        """The shared ``[run]`` settings (seed, generations, workers, out)."""

    @property
    def scheduler(self) -> str | None:
        """``[run] scheduler``, kept out of the config the run records (not its identity)."""

    def search(self, run_dir: RunDir, *, resume: bool, force: bool,
               reporter: Reporter) -> RunOutcome[Any]:
        """Run (or resume) the generations; writes the checkpoint and log, nothing final."""

    def finish(self, outcome: RunOutcome[Any], command: str, console: Console) -> None:
        """Test, simplify and write the final outputs of a finished search; print them."""


@dataclass(frozen=True)
class Artifact:
    """A file a command was given: a policy (``dtcc.policy/1``) or a team (``dtcc.team/1``)."""

    path: Path
    data: dict[str, Any]
    """The parsed JSON (only parsed: each kind loads and validates its own format)."""

    @property
    def format(self) -> str:
        """The file's ``format`` tag."""
        value = self.data.get("format")
        return value if isinstance(value, str) else ""


@dataclass(frozen=True)
class TestRequest:
    """``dtcc test``'s options; a kind refuses, in one line, those it cannot honour."""

    episodes: int = 100
    seed: int = 0
    as_json: bool = False
    baseline: str | None = None
    noise: str = "0"
    horizon: int | None = None
    plot: Path | None = None
    regions: bool = False
    inputs: str | None = None
    record: bool = False
    data: Path | None = None
    max_cycles: int | None = None
    max_steps: int | None = None
    force: bool = False
    """Replace an existing figure (``--plot``, ``noise.png``...); never the policy itself."""

    def refuse(self, kind: str, *names: str) -> None:
        """One line naming the given options that ``kind`` does not take."""
        defaults = TestRequest()
        given = [f"--{n.replace('_', '-')}" for n in names
                 if getattr(self, n) != getattr(defaults, n)]
        if given:
            raise ConfigError("dtcc test", f"{', '.join(given)} {_apply(given)} to {kind}")


@dataclass(frozen=True)
class SimplifyRequest:
    """``dtcc simplify``'s options."""

    out: Path
    episodes: int = 100
    seed: int = 0
    proof_only: bool = False
    data: Path | None = None
    rounded: bool = False
    force: bool = False
    """Replace an existing ``out`` (never the input): the command checked it before the work."""
    round_mode: str = "empirical"
    """With ``rounded``: ``empirical`` (the test episodes' states) or ``proven`` (the bounds)."""


@dataclass(frozen=True)
class RunKind:
    """One run kind: what it evolves, its files, and what every command does with them."""

    name: str
    evolves: str
    """One line for the README's table and ``--help``."""
    sections: tuple[str, ...]
    """Its config's TOML sections."""
    metrics: tuple[str, ...]
    """``dtcc test --json`` keys beyond the common ``mean std episodes seed``."""
    targets: tuple[str, ...]
    """What ``dtcc compile --target`` accepts for its artefacts."""
    configure: Callable[[RunRequest], ConfiguredRun]
    """The request's config, loaded and validated, with its overrides applied."""
    claims: Callable[[Artifact], bool]
    """Whether an artefact is this kind's."""
    test: Callable[[Artifact, TestRequest], dict[str, Any]]
    """``dtcc test``: prints the figures (a table or JSON) and returns them."""
    render: Callable[[Artifact, str, str], dict[str, str]]
    """``dtcc compile``: file name → text for a target and a base name."""
    simplify: Callable[[Artifact, SimplifyRequest], None]
    """``dtcc simplify``: writes the simplified artefact and prints its report."""
    review: Callable[[Artifact, str | None], Any] | None = None
    """The policy ``inspect``/``verify``/``explain`` reason over (over the feature stage's
    outputs, of one agent for a team: the ``--agent`` given); None: they do not apply."""
    review_note: str = ""
    """Why the review tools do not apply, when ``review`` is None."""
    searcher: Callable[..., RunOutcome[Any]] | None = None
    """Gymnasium kinds: the search over a ``RunConfig`` that :func:`evolve` calls."""
    common_keys: tuple[str, ...] = field(default=("mean", "std", "episodes", "seed"))


def get_kind(name: str) -> RunKind:
    """The registered kind ``name``."""
    if name not in KINDS:
        raise ConfigError("kind", f"unknown run kind {name!r}; known: {', '.join(KINDS)}")
    kind: RunKind = importlib.import_module(f"dtcc.kinds.{name}.kind").KIND
    return kind


def kind_for_config(request: RunRequest) -> tuple[RunKind, ConfiguredRun]:
    """The kind a ``dtcc evolve`` request runs, and its configured run."""
    from dtcc.config import task_kind

    named = task_kind(request.config) if request.config is not None else None
    if named is not None and named not in _GYMNASIUM and named != "gymnasium":
        if named not in KINDS:
            others = ", ".join(k for k in KINDS if k not in _GYMNASIUM)
            raise ConfigError(f"{request.config}: task.kind", f"unknown run kind {named!r} "
                              f"(known: {others}; none for a gymnasium task)")
        kind = get_kind(named)
        request.refuse_gymnasium_flags(kind.name)
        return kind, kind.configure(request)
    kind = get_kind(_gymnasium_kind(request))
    return kind, kind.configure(request)


def _gymnasium_kind(request: RunRequest) -> str:
    """``continuous`` for a task with continuous actions (chapter 4), else ``discrete``."""
    from dtcc.kinds.workspace import resolve_config, task_for

    config = resolve_config(request.config, request.grammar, request.env, {})
    return "continuous" if task_for(config).output_kind == "continuous" else "discrete"


def evolve(config: Any, run_dir: RunDir, **options: Any) -> RunOutcome[Any]:
    """Library entry for a gymnasium ``RunConfig``: the discrete or the continuous search.

    ``options`` are the kinds' ``search`` keywords (``resume``, ``force``, ``reporter``,
    ``clock``, ``grammar``).
    """
    from dtcc.kinds.workspace import task_for

    name = "continuous" if task_for(config).output_kind == "continuous" else "discrete"
    searcher = get_kind(name).searcher
    assert searcher is not None, name
    return searcher(config, run_dir, **options)


_FALLBACK = "discrete"
"""The kind asked last whether a file is its own: it takes what no other kind claims (an
unreadable file too), and its loader says what is wrong with it."""


def read_artifact(path: Path) -> Artifact:
    """A policy or team file, parsed if it can be (else empty: its kind's loader reports)."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        data = {}
    return Artifact(Path(path), data if isinstance(data, dict) else {})


def kind_for_artifact(path: Path) -> tuple[RunKind, Artifact]:
    """The kind that wrote ``path``, and the parsed file."""
    artifact = read_artifact(path)
    for name in sorted(KINDS, key=lambda n: n == _FALLBACK):
        kind = get_kind(name)
        if kind.claims(artifact):
            return kind, artifact
    raise DtccError(str(path), f"no run kind reads this file (format {artifact.format!r})")


def section(artifact: Artifact, *keys: str) -> Any:
    """``artifact.data[k1][k2]...``, or None where a level is missing or not an object."""
    value: Any = artifact.data
    for key in keys:
        value = value.get(key) if isinstance(value, dict) else None
    return value


def review_policy(path: Path, agent: str | None = None) -> Any:
    """The policy ``inspect``/``verify``/``explain`` reason over, or one line saying why not."""
    kind, artifact = kind_for_artifact(path)
    if kind.review is None:
        raise DtccError(str(path), kind.review_note or f"{kind.name} files are not reviewable")
    return kind.review(artifact, agent)


def single_policy(artifact: Artifact, agent: str | None) -> Any:
    """A one-tree policy file as the review tools read it (``--agent`` is for teams)."""
    from dtcc.policy import load

    if agent is not None:
        raise ConfigError("--agent", f"applies to team files; {artifact.path} holds one tree")
    return load(artifact.path)
