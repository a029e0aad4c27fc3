"""``dtcc grammar check|sample``: what a grammar author runs before spending a day evolving.

Errors are raised as ``GrammarError`` and printed by ``dtcc.cli.main`` as one line with
exit status 2; this module only prints successful results.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from dtcc.errors import GrammarError
from dtcc.grammar import Grammar, load
from dtcc.resources import grammar_path

__all__ = ["app"]

app = typer.Typer(
    name="grammar",
    help="Check BNF grammars and sample phenotypes from them.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

_DEFINE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)=(-?[0-9]+)$")
_DEFINE_HELP = "Bind a GE_RANGE name, e.g. --define n_inputs=4 (repeatable)."


def _bindings(defines: list[str]) -> dict[str, int]:
    out: dict[str, int] = {}
    for define in defines:
        match = _DEFINE.match(define.strip())
        if match is None:
            raise GrammarError("--define", f"expected name=integer, got {define!r}")
        out[match.group(1)] = int(match.group(2))
    return out


def _resolve(file: str) -> Path:
    """A path as given, or else a shipped grammar by name (``cartpole_orthogonal``)."""
    path = Path(file)
    if path.exists() or "/" in file or "\\" in file:
        return path
    shipped = grammar_path(file)
    return shipped if shipped.exists() else path


def _load(file: str, defines: list[str]) -> Grammar:
    return load(_resolve(file), bindings=_bindings(defines))


@app.command("check")
def check(
    file: str = typer.Argument(..., help="A .bnf file, or the name of a shipped grammar."),
    define: list[str] = typer.Option([], "--define", "-D", help=_DEFINE_HELP),  # noqa: B008
) -> None:
    """Load a grammar, report its warnings and statistics; exit 2 if it is malformed."""
    grammar = _load(file, define)
    console = Console(highlight=False, soft_wrap=True)
    console.print(f"grammar {escape(grammar.name)}: ok (start <{escape(grammar.start)}>)")
    for warning in grammar.warnings:
        console.print(f"warning: {escape(str(warning))}")
    stats = grammar.stats()
    table = Table(title=None, show_header=True, header_style="bold")
    table.add_column("statistic")
    table.add_column("value", justify="right")
    expected = "inf" if math.isinf(stats.expected_codons) else f"{stats.expected_codons:.6g}"
    table.add_row("rules", str(stats.rules))
    table.add_row("alternatives", str(stats.alternatives))
    table.add_row("min derivation depth", str(stats.min_depth))
    table.add_row("expected codons", expected)
    table.add_row("warnings", str(len(grammar.warnings)))
    table.add_row("sha256", grammar.sha256[:16])
    console.print(table)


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
    grammar = _load(file, define)
    children = np.random.SeedSequence(seed).spawn(n)
    for child in children:
        text = grammar.sample(np.random.default_rng(child), max_depth=max_depth)
        typer.echo(text.replace("\n", "\\n"))
