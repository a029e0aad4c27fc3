"""What every target needs before it prints anything: a checked program and the layout.

Emitters never see a ``Learned()`` leaf: ``resolve`` replaces each by the action the
policy's leaf table recorded, or refuses the policy. Nested if/else layout is computed here
once, iteratively (evolved trees can nest deeply), with the target supplying only the
spelling of a header, an ``else`` and a leaf.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import jinja2

from dtcc import __version__
from dtcc.emit.names import Namer, one_line
from dtcc.ir import walk
from dtcc.ir.features import StageCode, stage_for
from dtcc.ir.leaves import resolve_leaves
from dtcc.ir.limits import check_depth
from dtcc.ir.nodes import Action, Compare, Leaf, Split, Tree
from dtcc.ir.printers import print_expr
from dtcc.ir.program import InputSpec, Program
from dtcc.ir.typecheck import typecheck
from dtcc.metrics import complexity, depth, leaves, splits
from dtcc.policy import Policy
from dtcc.resources import templates_dir

__all__ = ["DASH", "Syntax", "action_names", "environment", "input_locals", "metric_rows",
           "nest", "resolve", "rules_heading", "stage_code", "version"]

DASH = "—"


def version() -> str:
    """The dtcc version stamped into generated files."""
    return __version__


def _load_template(name: str) -> str:
    path = templates_dir()
    for part in name.split("/"):
        path = path / part
    if not path.is_file():
        raise jinja2.TemplateNotFound(name)
    return path.read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    """The one Jinja environment: strict, no escaping, whitespace exactly as written.

    A ``FunctionLoader`` over the ``Traversable`` keeps templates loadable from a wheel.
    """
    return jinja2.Environment(
        loader=jinja2.FunctionLoader(_load_template), undefined=jinja2.StrictUndefined,
        trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True, autoescape=False,
    )


def resolve(policy: Policy) -> Program:
    """The policy's program with every ``Learned()`` leaf replaced by its recorded action.

    Raises:
        DtccError: a learned leaf has no recorded action, the tree is deeper than
            ``dtcc.ir.limits`` allows, the result does not type-check, or the feature stage
            cannot be emitted (unknown kind, infinite or empty bounds).
    """
    program = policy.program
    actions = {leaf_id: stats.action for leaf_id, stats in policy.leaves.items()}
    tree = resolve_leaves(program.tree, actions, slots=program.outputs.kind == "continuous")
    check_depth(tree, "tree")
    typecheck(tree, program.signature)
    stage_for(program.features.kind, program.inputs)
    return replace(program, tree=tree)


def action_names(program: Program) -> list[str]:
    """Names of the discrete actions or class labels (``action k`` where the task has none)."""
    names = list(program.outputs.names)
    used = [leaf.output.k for leaf in walk.leaves(program.tree)
            if isinstance(leaf.output, Action)]
    count = max([len(names), *(k + 1 for k in used)])
    return names + [f"action {k}" for k in range(len(names), count)]


def stage_code(program: Program) -> StageCode:
    """What the program's feature stage emits (registered in ``dtcc.ir.features``)."""
    return stage_for(program.features.kind).code(program.inputs)


def rules_heading(program: Program) -> str:
    """The line above the DSL text in code comments; says what names mean in the rules."""
    return stage_code(program).rules_heading


def describe_input(spec: InputSpec) -> str:
    """``label [unit]`` for comments, falling back to the name when there is no label."""
    text = spec.label or spec.name
    return f"{text} [{spec.unit}]" if spec.unit else text


def _number(value: Any, digits: int = 4) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isfinite(value) and 1e4 <= abs(value) < 1e15:
            return f"{value:.0f}"
        return f"{value:.{digits}g}" if math.isfinite(value) else str(value)
    return one_line(str(value))  # user text: one table cell or comment line, always encodable


def metric_rows(policy: Policy, program: Program) -> list[tuple[str, str]]:
    """(label, value) pairs of the scores and structure; missing scores show as a dash.

    Structure is recomputed from the emitted tree, so it always describes what is shown.
    """
    m = policy.metrics

    def get(key: str) -> str:
        value = m.get(key)
        return DASH if value is None else _number(value)

    if m.get("test_mean") is None:
        test = DASH
    else:
        std = m.get("test_std")
        test = f"{_number(m['test_mean'])} ± {DASH if std is None else _number(std)}"
    tree = program.tree
    structure = [("complexity M", _number(complexity(tree))), ("splits", str(splits(tree))),
                 ("depth", str(depth(tree))), ("leaves", str(leaves(tree)))]
    if program.task_kind == "tabular":
        # A table's model: the held-out test fold's score and size, and the training score
        # the search optimised (its objective and fold aggregation are in metrics.json).
        headline = "test MSE" if program.outputs.kind == "regression" else "test accuracy"
        return [(headline, get("test_mean")), ("test rows", get("test_episodes")),
                ("training score (search objective)", get("train_mean")), *structure]
    share = m.get("solved_share")
    return [
        ("test mean ± std", test),
        ("test episodes", get("test_episodes")),
        ("solved share", DASH if share is None else f"{_number(100.0 * float(share))} %"),
        ("solved", get("solved")),
        ("train mean", get("train_mean")),
        *structure,
    ]


def input_locals(program: Program, namer: Namer, read: Callable[[int], str],
                 assign: Callable[[str, str, str], str]) -> tuple[list[str], dict[int, str]]:
    """Local lines for the inputs the tree reads, and the local each tree input is read from.

    Each read input ``i`` becomes ``assign(name, read(i), comment)``; an input the feature
    stage derives gets a second local holding its expression over the raw locals, printed
    as plain arithmetic (``StageCode.derived`` never divides by zero, so Python's ``/``
    cannot raise, and C's is IEEE anyway).
    """
    code = stage_code(program)
    lines: list[str] = []
    names: dict[int, str] = {}
    raw_names = [s.name for s in program.inputs]
    for i in sorted(walk.tree_vars(program.tree)):
        spec = program.inputs[i]
        lines.append(assign(spec.name, read(i), describe_input(spec)))
        names[i] = spec.name
        derived = code.derived[i]
        if derived is not None:
            names[i] = namer.fresh(f"{spec.name}_{code.suffix}")
            lines.append(assign(names[i], print_expr(derived, raw_names.__getitem__),
                                code.comment))
    return lines, names


@dataclass(frozen=True)
class Syntax:
    """How a language spells nested if/else; ``{c}`` in a header is the condition."""

    if_: str
    elif_: str
    else_: str
    close: str | None
    indent: str = "    "


PYTHON_SYNTAX = Syntax("if {c}:", "elif {c}:", "else:", None)
C_SYNTAX = Syntax("if ({c}) {{", "}} else if ({c}) {{", "}} else {{", "}")


def nest(tree: Tree, syntax: Syntax, cond: Callable[[Compare], str],
         leaf: Callable[[Leaf], list[str]], level: int = 1) -> list[str]:
    """The tree as nested if/else lines, ``else if`` chains kept flat, iteratively.

    Args:
        tree: The (resolved) tree.
        syntax: The language's spelling.
        cond: Prints a split's test.
        leaf: Prints a leaf's statements (without indentation).
        level: Indentation level of the outermost statement.
    """
    lines: list[str] = []
    # Items: a finished line, or (node, level, keyword) with keyword "if"/"elif"/"" (a leaf
    # or a tree that starts a statement).
    stack: list[str | tuple[Tree, int, str]] = [(tree, level, "if")]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            lines.append(item)
            continue
        node, depth_, keyword = item
        pad = syntax.indent * depth_
        match node:
            case Leaf():
                lines.extend(pad + text for text in leaf(node))
            case Split(test=test, then=then, other=other):
                header = syntax.elif_ if keyword == "elif" else syntax.if_
                lines.append(pad + header.format(c=cond(test)))
                rest: list[str | tuple[Tree, int, str]] = []
                if isinstance(other, Split):
                    rest.append((other, depth_, "elif"))
                else:
                    rest.append(pad + syntax.else_.format())
                    rest.append((other, depth_ + 1, ""))
                    if syntax.close is not None:
                        rest.append(pad + syntax.close)
                stack.extend(reversed([(then, depth_ + 1, ""), *rest]))
            case _:
                raise TypeError(f"not a tree node: {type(node).__name__}")
    return lines
