"""``dtcc inspect``: show a tree and its interpretability figures before anyone deploys it.

``dtcc inspect --expr "if x[0] < 0.5 then action(0) else action(1)"`` reads policy DSL text;
``dtcc inspect POLICY`` reads a ``*.policy.json`` artefact (and names the inputs as the task
does). ``--json`` prints one object, ``complexity_M, depth, splits, leaves, inputs_used``, for
scripts; otherwise a rich tree and a table. Errors are ``DtccError``s that ``dtcc.cli.main``
prints as one line.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text
from rich.tree import Tree as RichTree

from dtcc.errors import DtccError
from dtcc.ir.nodes import Action, Compare, Leaf, Output, Split, Tree
from dtcc.ir.parse import parse
from dtcc.ir.program import Program
from dtcc.ir.text import compare_to_text, output_text
from dtcc.metrics import summary

__all__ = ["register"]


def register(app: typer.Typer) -> None:
    """Add the ``inspect`` command to the ``dtcc`` application."""
    app.command("inspect", help="Show a policy tree and its complexity M.")(inspect)


def inspect(
    policy: Annotated[Path | None, typer.Argument(help="A *.policy.json file.")] = None,
    expr: Annotated[str | None, typer.Option("--expr", help="Policy DSL text.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    agent: Annotated[str | None, typer.Option(
        "--agent", help="Team files: the agent whose tree to show.")] = None,
) -> None:
    """Show a policy tree and its complexity M."""
    tree, names, program = _load(policy, expr, agent)
    figures = summary(tree)
    if as_json:
        typer.echo(json.dumps(figures))
        return
    console = Console()
    console.print(_render(tree, names, _Words(program) if program is not None else None))
    table = Table(title="metrics")
    table.add_column("metric")
    table.add_column("value", justify="right")
    for key, value in figures.items():
        shown = ", ".join(_name(i, names) for i in value) if isinstance(value, list) else value
        table.add_row(key, Text(str(shown)))
    console.print(table)


def _load(policy: Path | None, expr: str | None, agent: str | None = None
          ) -> tuple[Tree, Sequence[str] | None, Program | None]:
    """The tree to show and the task's input names (``None`` for DSL text: ``x[i]``)."""
    if (policy is None) == (expr is None):
        raise DtccError("inspect", "give either a POLICY file or --expr TEXT")
    if expr is not None or policy is None:
        return parse(expr or ""), None, None
    from dtcc.kinds.registry import review_policy

    loaded = review_policy(policy, agent)
    program = loaded.program
    return program.tree, tuple(spec.name for spec in program.inputs), program


def _name(index: int, names: Sequence[str] | None) -> str:
    return names[index] if names is not None and index < len(names) else f"x[{index}]"


class _Words:
    """A policy's tests and leaves as its rule sheet words them: raw units, output names.

    A tree behind a feature stage (a table's min-max scaling) tests scaled values; a person
    reads ``worst area > 2000``, not ``x[23] > 0.41``, and ``malignant``, not ``action(1)``.
    """

    def __init__(self, program: Program) -> None:
        self.program = program
        self.names = program.outputs.names
        self.staged = program.features.kind != "identity"

    def test(self, test: Compare, names: Sequence[str] | None) -> str:
        if not self.staged:
            return compare_to_text(test, names)
        from dtcc.emit.prose import describe

        return describe(test, self.program, lambda text: text).yes

    def output(self, output: Output) -> str:
        if isinstance(output, Action) and 0 <= output.k < len(self.names):
            return self.names[output.k]
        return output_text(output)


def _render(tree: Tree, names: Sequence[str] | None, words: _Words | None = None
            ) -> RichTree:
    """The tree as nested rich nodes: ``if <test>`` with ``then``/``else`` children."""
    root = RichTree(Text("policy", style="bold"))
    stack: list[tuple[Tree, RichTree, str]] = [(tree, root, "")]
    while stack:
        node, parent, prefix = stack.pop()
        match node:
            case Leaf(id=leaf_id, output=output):
                said = words.output(output) if words else output_text(output)
                parent.add(Text(f"{prefix}{said}  (leaf {leaf_id})"))
            case Split(test=test, then=then, other=other):
                said = words.test(test, names) if words else compare_to_text(test, names)
                branch = parent.add(Text(f"{prefix}if {said}"))
                stack.append((other, branch, "else: "))
                stack.append((then, branch, "then: "))
            case _:
                raise TypeError(f"not a tree node: {type(node).__name__}")
    return root
