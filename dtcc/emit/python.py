"""Emit a policy as one dependency-free Python module (standard library only).

The module exposes ``ACTIONS``, ``INPUTS`` and ``act(observation)`` (tabular models also
``predict``, of which ``act`` is an alias), applies the feature
stage, and runs as a script (``python policy.py 0.1 0.0 0.02 0.3`` prints the action).
Everything that varies is computed here as strings; ``templates/python/module.py.j2`` only
lays it out.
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
from dtcc.errors import DtccError
from dtcc.ir.nodes import Action, Leaf, Slot, Value
from dtcc.ir.printers import format_float
from dtcc.ir.program import Program
from dtcc.ir.text import to_text
from dtcc.ir.walk import depth, tree_vars
from dtcc.policy import Policy

__all__ = ["emit_python"]

# CPython's tokenizer allows 100 indentation levels; keep a margin for the function body.
_MAX_DEPTH: Final = 95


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
        DtccError: ``name`` or a used input name cannot be a Python identifier here, or the
            tree nests deeper than CPython's indentation limit.
    """
    check_identifier(name, "--name", PYTHON_RESERVED, "Python")
    for i in tree_vars(program.tree):
        spec = program.inputs[i]
        check_identifier(spec.name, f"task.inputs[{i}].name", PYTHON_RESERVED, "Python")
    if depth(program.tree) > _MAX_DEPTH:
        raise DtccError("tree", f"nests deeper than {_MAX_DEPTH} splits, more than Python's "
                                "indentation limit allows")
    local_lines, var_names = _locals(program)
    used = Used()
    body = nest(program.tree, PYTHON_SYNTAX,
                lambda test: python_compare(test, var_names.__getitem__, used),
                _leaf(program, action_names(program)))
    context = {
        "docstring": _docstring(policy, program),
        "inputs": _strings([s.name for s in program.inputs]),
        "n_inputs": len(program.inputs),
        "input_lines": [_in_docstring(f"{i}  {s.name}: {one_line(describe_input(s))}")
                        for i, s in enumerate(program.inputs)],
        "locals": local_lines, "body": body,
        "uses_obs": bool(local_lines), "tabular": program.task_kind == "tabular",
        "div": "_div" in used.names, "min": "_min" in used.names, "max": "_max" in used.names,
        **_outputs(program),
    }
    text = environment().get_template("python/module.py.j2").render(**context)
    return {f"{name}.py": text}
