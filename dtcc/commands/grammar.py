"""``dtcc grammar check|sample``: what a grammar author runs before spending a day evolving.

Errors are raised as ``GrammarError`` and printed by ``dtcc.cli.main`` as one line with
exit status 2; this module only prints successful results.
"""

from __future__ import annotations

import math
import re
import sys
import threading
import time
from pathlib import Path
from types import TracebackType

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from dtcc.errors import GrammarError
from dtcc.grammar import Grammar, GrammarStats, load
from dtcc.grammar.check import DENSE_LIMIT
from dtcc.grammar.parse import decimal_int
from dtcc.resources import grammar_path, shipped_grammars
from dtcc.validate import check_int

__all__ = ["StageLog", "app"]

app = typer.Typer(
    name="grammar",
    help="Check BNF grammars, sample phenotypes from them, list the shipped ones.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

_DEFINE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)=(-?)([0-9]+)$")
_DEFINE_HELP = "Bind a GE_RANGE name, e.g. --define n_inputs=4 (repeatable)."
_LISTED = 10
"""Warnings listed one per line; the rest are counted, so 20 000 unused rules stay legible."""
MAX_SAMPLES = 100_000
"""Most phenotypes ``grammar sample`` prints in one call."""


def _bindings(defines: list[str]) -> dict[str, int]:
    out: dict[str, int] = {}
    for define in defines:
        match = _DEFINE.match(define.strip())
        if match is None:
            raise GrammarError("--define", f"expected name=integer, got {define[:40]!r}")
        name, sign, digits = match.groups()
        value = decimal_int(digits) * (-1 if sign else 1)
        out[name] = check_int(f"--define {name}", value, error=GrammarError)
    return out


def _resolve(file: str) -> Path:
    """A path as given, or else a shipped grammar by name (``cartpole_orthogonal``)."""
    path = Path(file)
    if path.exists() or "/" in file or "\\" in file:
        return path
    shipped = grammar_path(file)
    if shipped.exists():
        return shipped
    raise GrammarError(
        file, "no such file, nor a shipped grammar of that name (`dtcc grammar list` names them)"
    )


class StageLog:
    """Plain progress lines on stderr while a long check runs and stderr is not a terminal.

    A log file or CI cannot redraw a bar, and silence for minutes reads as a hang; so every
    ``every`` seconds a heartbeat prints ``dtcc: <label>: <stage> (<t> s)``, and a final
    line says how long it all took.  A quick check, or one watched on a terminal, prints
    nothing.
    """

    def __init__(self, label: str, every: float = 2.0, enabled: bool | None = None) -> None:
        self.label, self.every = label, every
        self.enabled = (not sys.stderr.isatty()) if enabled is None else enabled
        self.stage = "starting"
        self.start = time.monotonic()
        self.shown = False
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._beat, daemon=True)

    def __call__(self, stage: str) -> None:
        """Name the stage now running."""
        self.stage = stage

    def __enter__(self) -> StageLog:
        if self.enabled:
            self._thread.start()
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()
        if self.shown and kind is None:
            self._line(f"done in {time.monotonic() - self.start:.1f} s")

    def _beat(self) -> None:
        while not self._stop.wait(self.every):
            self._line(f"{self.stage} ({time.monotonic() - self.start:.0f} s)")

    def _line(self, text: str) -> None:
        self.shown = True
        print(f"dtcc: {self.label}: {text}", file=sys.stderr, flush=True)


def _load(file: str, defines: list[str], log: StageLog | None = None) -> Grammar:
    return load(_resolve(file), bindings=_bindings(defines), progress=log)


def _count(value: int) -> str:
    text = str(value)
    return text if len(text) <= 15 else f"about 10^{len(text) - 1}"


@app.command("check")
def check(
    file: str = typer.Argument(..., help="A .bnf file, or the name of a shipped grammar."),
    define: list[str] = typer.Option([], "--define", "-D", help=_DEFINE_HELP),  # noqa: B008
) -> None:
    """Load a grammar, report its warnings and statistics; exit 2 if it is malformed."""
    with StageLog("grammar check") as log:
        grammar = _load(file, define, log)
        log("statistics")
        stats = grammar.stats()
    console = Console(highlight=False, soft_wrap=True)
    console.print(f"grammar {escape(grammar.name)}: ok (start <{escape(grammar.start)}>)")
    for line in _warning_lines(grammar):
        console.print(escape(line))
    console.print(_table(grammar, stats))
    note = _codons_note(stats)
    if note:
        console.print(escape(note))


def _warning_lines(grammar: Grammar) -> list[str]:
    """Real warnings one per line (at most ``_LISTED``); unit productions as one note."""
    listed = [w for w in grammar.warnings if w.kind != "unit"]
    lines = [f"warning: {w}" for w in listed[:_LISTED]]
    if len(listed) > _LISTED:
        lines.append(f"warning: ... and {len(listed) - _LISTED:,} more like these")
    units = [name for name, rule in grammar.rules.items() if len(rule.choices) == 1]
    if units:
        names = ", ".join(f"<{name}>" for name in units[:5]) + (", ..." if len(units) > 5 else "")
        lines.append(
            f"note: {len(units):,} unit production{'s' if len(units) > 1 else ''} ({names}): "
            "each has one alternative, so expanding it reads a codon that chooses nothing; "
            "harmless, and intended in the thesis grammars (Algorithm 2 reads a codon per "
            "expansion)"
        )
    return lines


def _table(grammar: Grammar, stats: GrammarStats) -> Table:
    table = Table(title=None, show_header=True, header_style="bold")
    table.add_column("statistic")
    table.add_column("value", justify="right")
    codons = stats.expected_codons
    expected = f"{codons:.6g}" if math.isfinite(codons) else str(codons)
    units = sum(1 for w in grammar.warnings if w.kind == "unit")
    table.add_row("rules", _count(stats.rules))
    table.add_row("alternatives", _count(stats.alternatives))
    table.add_row("min derivation depth", _count(stats.min_depth))
    table.add_row("min codons", _count(stats.min_codons))
    table.add_row("expected codons", expected)
    table.add_row("warnings", _count(len(grammar.warnings) - units))
    table.add_row("unit productions", _count(units))
    table.add_row("sha256", grammar.sha256[:16])
    return table


def _codons_note(stats: GrammarStats) -> str:
    """One line saying what an infinite or missing expected codon count means."""
    if math.isinf(stats.expected_codons):
        return (
            "note: expected codons is the mean number of codons a uniformly random genotype "
            "reads; inf because the recursion is critical or supercritical (a recursive "
            "expansion opens on average one or more new subtrees, as in the thesis' trees), so "
            "the mean diverges; in GE the genotype length caps the count (a genotype that runs "
            "out is invalid), and min codons is the shortest complete derivation"
        )
    if math.isnan(stats.expected_codons):
        return (
            f"note: expected codons not computed: a cycle of more than {DENSE_LIMIT} mutually "
            "recursive rules (the exact analysis is cubic in its size)"
        )
    return ""


@app.command("list")
def list_grammars() -> None:
    """List the shipped grammars, usable by name here and as a config's grammar path."""
    rows = shipped_grammars()
    width = max((len(name) for name, _ in rows), default=0)
    for name, summary in rows:
        typer.echo(f"{name:<{width}}  {summary}")


@app.command("sample")
def sample(
    file: str = typer.Argument(..., help="A .bnf file, or the name of a shipped grammar."),
    seed: int = typer.Option(0, "--seed", "-s", help="Seed of the random derivations."),
    n: int = typer.Option(5, "-n", "--count", min=0, help="How many phenotypes to print."),
    define: list[str] = typer.Option([], "--define", "-D", help=_DEFINE_HELP),  # noqa: B008
    max_depth: int = typer.Option(
        20, "--max-depth", min=1, help="Derivation depth bound (soft if the grammar needs more)."
    ),
) -> None:
    """Print random valid phenotypes, one per line (inner line breaks are shown escaped).

    Each phenotype has its own child of ``SeedSequence(seed)``, so the first k lines are
    the same whatever ``-n`` is.
    """
    check_int("--seed", seed, 0)
    check_int("--count", n, 0, MAX_SAMPLES)
    grammar = _load(file, define)
    children = np.random.SeedSequence(seed).spawn(n)
    for child in children:
        text = grammar.sample(np.random.default_rng(child), max_depth=max_depth)
        typer.echo(text.replace("\n", "\\n"))
