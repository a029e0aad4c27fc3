"""Emit a policy as one dependency-free Python module (standard library only).

The module exposes ``ACTIONS``, ``INPUTS`` and ``act(observation)`` (tabular models also
``predict``, of which ``act`` is an alias), applies the feature
stage, and runs as a script (``python policy.py 0.1 0.0 0.02 0.3`` prints the action).
Everything that varies is computed here as strings; ``templates/python/module.py.j2`` only
lays it out.

CPython refuses more than 100 indentation levels, and the IR accepts trees up to
``MAX_SPLIT_DEPTH`` (200) splits deep. A tree deeper than :data:`_MAX_DEPTH` splits is laid
out over helper functions: every block that would start at indentation level :data:`_CUT`
becomes ``return _subtree_K(inputs...)``, a module-level function holding that subtree,
cut again the same way. Calls reach at most ``200 / 89`` functions deep and the tests run
in the same order on the same doubles, so the answers are the same; trees the limit
already allowed keep their single function, byte for byte.
"""

from __future__ import annotations

import textwrap
from typing import Any, Final

from dtcc.emit.common import (
    PYTHON_SYNTAX,
    action_names,
    describe_input,
    environment,
    input_locals,
    metric_rows,
    nest,
    rules_heading,
    version,
)
from dtcc.emit.exprs import Used, python_compare
from dtcc.emit.names import PYTHON_RESERVED, Namer, check_identifier, one_line
from dtcc.ir.nodes import Action, Leaf, Slot, Split, Tree, Value
from dtcc.ir.printers import format_float
from dtcc.ir.program import Program
from dtcc.ir.text import to_text
from dtcc.ir.walk import depth, tree_vars
from dtcc.policy import Policy

__all__ = ["emit_python"]

# CPython's tokenizer allows 100 indentation levels; keep a margin for the function body.
_MAX_DEPTH: Final = 95
"""Deepest tree laid out as one function (deeper ones continue in helper functions)."""
_CUT: Final = 90
"""Indentation level at which a deep tree's block continues in a helper function."""


def _locals(program: Program) -> tuple[list[str], dict[int, str]]:
    """Assignment lines for the inputs the tree reads, and the name each tree input has."""
    return input_locals(program, Namer(PYTHON_RESERVED | {s.name for s in program.inputs}),
                        lambda i: f"float(observation[{i}])",
                        lambda name, value, comment: f"{name} = {value}  # {one_line(comment)}")


def _tuple(values: tuple[float, ...]) -> str:
    items = [format_float(v) for v in values]
    return f"({items[0]},)" if len(items) == 1 else f"({', '.join(items)})"


def _strings(items: list[str]) -> str:
    texts = ", ".join(repr(item) for item in items)
    return f"({texts},)" if len(items) == 1 else f"({texts})"


def _leaf(program: Program, names: list[str]) -> Any:
    def leaf(node: Leaf) -> list[str]:
        match node.output:
            case Action(k=k):
                return [f"return {k}  # {one_line(names[k])}"]
            case Slot(k=k):
                return [f"return {_tuple(program.outputs.table[k])}  # slot {k}"]
            case Value(v=v):
                return [f"return {format_float(v)}"]
            case _:
                raise TypeError(f"not a resolved leaf output: {type(node.output).__name__}")

    return leaf


def _cut(tree: Tree, found: list[Tree], calls: dict[int, tuple[Leaf, int]]) -> Tree:
    """``tree`` with each block starting at level :data:`_CUT` replaced by a placeholder.

    Levels are those ``nest`` gives (the body at 1, a then-branch one deeper, an ``elif``
    at its parent's level, an else leaf one deeper). A replaced subtree is appended to
    ``found``; its placeholder leaf is keyed by ``id`` in ``calls`` with the subtree's index.
    Built bottom-up with an explicit stack.
    """
    done: list[Tree] = []
    stack: list[tuple[Tree, int, bool, bool]] = [(tree, 1, False, False)]
    while stack:
        node, level, block, expanded = stack.pop()
        if not isinstance(node, Split):
            done.append(node)
        elif expanded:
            other = done.pop()
            done.append(Split(node.test, done.pop(), other))
        elif block and level >= _CUT:
            placeholder = Leaf(0, Action(0))
            calls[id(placeholder)] = (placeholder, len(found))
            found.append(node)
            done.append(placeholder)
        else:
            chained = isinstance(node.other, Split)
            stack.append((node, level, block, True))
            stack.append((node.other, level if chained else level + 1, not chained, False))
            stack.append((node.then, level + 1, True, False))
    return done[0]


def _layout(tree: Tree, var_names: dict[int, str], cond: Any, leaf: Any,
            returns: str) -> tuple[list[str], list[str]]:
    """The body of ``act`` and the helper functions (lines) a deep tree continues in."""
    if depth(tree) <= _MAX_DEPTH:
        return nest(tree, PYTHON_SYNTAX, cond, leaf), []
    prefix = "_subtree"
    while any(name.startswith(prefix) for name in var_names.values()):
        prefix = "_" + prefix
    found: list[Tree] = []
    calls: dict[int, tuple[Leaf, int]] = {}

    def params(index: int) -> list[str]:
        return [var_names[i] for i in sorted(tree_vars(found[index]))]

    def placed(node: Leaf) -> list[str]:
        call = calls.get(id(node))
        if call is None or call[0] is not node:
            return list(leaf(node))
        return [f"return {prefix}_{call[1]}({', '.join(params(call[1]))})"]

    body = nest(_cut(tree, found, calls), PYTHON_SYNTAX, cond, placed)
    helpers: list[str] = []
    index = 0
    while index < len(found):  # ``found`` grows as the helpers' own deep blocks are cut
        names = params(index)
        inner = nest(_cut(found[index], found, calls), PYTHON_SYNTAX, cond, placed)
        helpers += ["", "", f"def {prefix}_{index}("
                    f"{', '.join(f'{n}: float' for n in names)}) -> {returns}:",
                    f'    """Part {index} of the tree (Python allows 100 indentation levels)."""',
                    *inner]
        index += 1
    return body, helpers


def _in_docstring(line: str) -> str:
    """A line that cannot end the docstring or start an escape sequence inside it."""
    return line.replace("\\", "\\\\").replace('"""', '\\"\\"\\"')


def _docstring(policy: Policy, program: Program) -> list[str]:
    rules = to_text(program.tree, indent=True, names=[s.name for s in program.inputs])
    metrics = "; ".join(f"{label} {value}" for label, value in metric_rows(policy, program))
    lines = [f"{one_line(program.task_id) or 'Decision-tree'} policy, compiled by dtcc "
             f"{version()}.", "", "Do not edit; recompile from the policy file.", "",
             rules_heading(program), ""]
    lines += ["    " + line for line in rules.splitlines()]
    lines += ["", *textwrap.wrap(f"Metrics: {metrics}.", 88), "",
              "NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch",
              "of every test it reaches; '!=' is the IEEE exception and is true."]
    return [_in_docstring(line) for line in lines]


def _outputs(program: Program) -> dict[str, Any]:
    kind = program.outputs.kind
    if kind == "continuous":
        rows = ", ".join(_tuple(row) for row in program.outputs.table)
        return {"kind": kind, "returns": "tuple[float, ...]",
                "actions": f"({rows},)" if len(program.outputs.table) == 1 else f"({rows})",
                "actions_type": "tuple[tuple[float, ...], ...]"}
    if kind == "regression":
        return {"kind": kind, "returns": "float", "actions": "()", "actions_type": "tuple[()]"}
    return {"kind": kind, "returns": "int", "actions_type": "tuple[str, ...]",
            "actions": _strings(action_names(program))}


def emit_python(policy: Policy, program: Program, name: str) -> dict[str, str]:
    """Render ``program`` (resolved, from ``policy``) as ``{name}.py``.

    Raises:
        DtccError: ``name`` or a used input name cannot be a Python identifier here.
    """
    check_identifier(name, "--name", PYTHON_RESERVED, "Python")
    for i in tree_vars(program.tree):
        spec = program.inputs[i]
        check_identifier(spec.name, f"task.inputs[{i}].name", PYTHON_RESERVED, "Python")
    local_lines, var_names = _locals(program)
    used = Used()
    outputs = _outputs(program)
    body, helpers = _layout(program.tree, var_names,
                            lambda test: python_compare(test, var_names.__getitem__, used),
                            _leaf(program, action_names(program)), outputs["returns"])
    context = {
        "docstring": _docstring(policy, program),
        "inputs": _strings([s.name for s in program.inputs]),
        "n_inputs": len(program.inputs),
        "input_lines": [_in_docstring(f"{i}  {s.name}: {one_line(describe_input(s))}")
                        for i, s in enumerate(program.inputs)],
        "locals": local_lines, "body": body, "helpers": helpers,
        "uses_obs": bool(local_lines), "tabular": program.task_kind == "tabular",
        "div": "_div" in used.names, "min": "_min" in used.names, "max": "_max" in used.names,
        **outputs,
    }
    text = environment().get_template("python/module.py.j2").render(**context)
    return {f"{name}.py": text}
