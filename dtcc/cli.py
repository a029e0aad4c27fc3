"""The ``dtcc`` command: a thin layer over the public Python API.

Every user mistake surfaces as a ``DtccError`` and is printed as one line,
``dtcc: error: <where>: <what>``, with exit status 2; ``--debug`` shows the traceback.
"""

from __future__ import annotations

import sys
from importlib import import_module

import typer

from dtcc import __version__
from dtcc.errors import DtccError

__all__ = ["app", "main"]

app = typer.Typer(
    name="dtcc",
    help="Evolve, compile and review interpretable decision-tree policies.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    # Help texts name TOML tables such as [run] and [task]: as rich markup they would vanish.
    rich_markup_mode=None,
)

# (module, sub-app name or None for top-level commands). A module that does not exist yet
# is skipped so the CLI grows issue by issue.
_COMMANDS: list[tuple[str, str | None]] = [
    ("dtcc.commands.grammar", "grammar"),
    ("dtcc.commands.evolve", None),
    ("dtcc.commands.test", None),
    ("dtcc.commands.compile", None),
    ("dtcc.commands.inspect", None),
    ("dtcc.commands.simplify", None),
    ("dtcc.commands.verify", None),
    ("dtcc.commands.explain", None),
]


_MOUNTED: set[str] = set()


def _mount(args: list[str]) -> None:
    """Import the invoked subcommand's module only (all of them for help or a typo).

    ``dtcc grammar check`` should not pay for importing gymnasium, sympy and matplotlib.
    """
    first = next((a for a in args if not a.startswith("-")), None)
    wanted = [(m, g) for m, g in _COMMANDS if m.rpartition(".")[2] == first] or _COMMANDS
    for module_name, group in wanted:
        if module_name in _MOUNTED:
            continue
        try:
            module = import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name == module_name:
                continue
            raise
        if group is None:
            module.register(app)
        else:
            app.add_typer(module.app, name=group)
        _MOUNTED.add(module_name)


@app.callback(invoke_without_command=True)
def _root(
    ctx: typer.Context,
    version: bool = typer.Option(False, "--version", help="Print the version and exit."),
    debug: bool = typer.Option(False, "--debug", help="Show tracebacks for errors."),
) -> None:
    if version:
        typer.echo(f"dtcc {__version__}")
        raise typer.Exit(0)
    if ctx.invoked_subcommand is None:
        typer.echo(ctx.get_help())
        raise typer.Exit(0)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status."""
    args = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args
    _mount(args)
    try:
        status = app(args=args, prog_name="dtcc", standalone_mode=False)
        if isinstance(status, int) and not isinstance(status, bool):
            return status
    except DtccError as exc:
        if debug:
            raise
        print(f"dtcc: error: {exc}", file=sys.stderr)
        return 2
    except typer.Exit as exc:
        return int(exc.exit_code or 0)
    except KeyboardInterrupt:
        print("dtcc: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        # Usage errors from click (vendored by recent typer) arrive here outside standalone mode.
        show = getattr(exc, "show", None)
        if callable(show) and hasattr(exc, "exit_code"):
            show()
            return int(getattr(exc, "exit_code", 2) or 2)
        if type(exc).__name__ == "Abort":
            return 130
        raise
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
