"""Emit a policy as C99: ``NAME.h`` (the interface) and ``NAME.c`` (the tree).

No heap, no mutable globals, no libm unless ``abs`` appears: the function reads ``obs``
(a tabular classifier: ``int NAME_predict(const double x[N])``),
applies the feature stage into ``const`` locals, and returns from nested if/else. C99's
``/`` is IEEE already; ``min``/``max`` are the interpreter's ternaries, not ``fmin``, whose
NaN handling differs. Floats print with ``repr`` digits, which C's ``strtod`` reads back as
the same double.
"""

from __future__ import annotations

import textwrap
from typing import Any

from dtcc.emit.common import (
    C_SYNTAX,
    action_names,
    describe_input,
    environment,
    input_locals,
    metric_rows,
    nest,
    rules_heading,
    version,
)
from dtcc.emit.exprs import Used, c_compare
from dtcc.emit.names import C_RESERVED, Namer, c_comment, c_string, check_identifier
from dtcc.ir.nodes import Action, Leaf, Slot, Value
from dtcc.ir.printers import format_float
from dtcc.ir.program import InputSpec, Program
from dtcc.ir.text import to_text
from dtcc.ir.walk import tree_vars
from dtcc.policy import Policy

__all__ = ["emit_c"]


def _bounds(spec: InputSpec) -> str:
    return f"{format_float(spec.low)} .. {format_float(spec.high)}"


def _locals(program: Program, reserved: frozenset[str],
            param: str) -> tuple[list[str], dict[int, str]]:
    """``const double`` lines for the inputs the tree reads, and each tree input's name."""
    return input_locals(
        program, Namer(reserved | {s.name for s in program.inputs}), lambda i: f"{param}[{i}]",
        lambda name, value, comment: f"const double {name} = {value}; /* {c_comment(comment)} */")


def _leaf(program: Program, names: list[str]) -> Any:
    def leaf(node: Leaf) -> list[str]:
        match node.output:
            case Action(k=k):
                return [f"return {k}; /* {c_comment(names[k])} */"]
            case Slot(k=k):
                row = program.outputs.table[k]
                stores = [f"out[{j}] = {format_float(v)};" for j, v in enumerate(row)]
                return [*stores, f"return; /* slot {k} */"]
            case Value(v=v):
                return [f"return {format_float(v)};"]
            case _:
                raise TypeError(f"not a resolved leaf output: {type(node.output).__name__}")

    return leaf


def _comment_block(policy: Policy, program: Program) -> list[str]:
    rules = to_text(program.tree, indent=True, names=[s.name for s in program.inputs])
    metrics = "; ".join(f"{label} {value}" for label, value in metric_rows(policy, program))
    lines = [rules_heading(program), ""]
    for line in rules.splitlines():
        body = line.lstrip(" ")
        lines.append("    " + line[: len(line) - len(body)] + c_comment(body))
    return [*lines, "", *textwrap.wrap(f"Metrics: {c_comment(metrics)}.", 88)]


def _interface(program: Program, name: str) -> dict[str, Any]:
    """Names of the generated interface; a tabular model is ``int NAME_predict(x)``."""
    upper = name.upper()
    kind = program.outputs.kind
    tabular = program.task_kind == "tabular"
    data: dict[str, Any] = {"kind": kind, "n_inputs_macro": f"{upper}_N_INPUTS",
                            "n_inputs": len(program.inputs), "guard": f"DTCC_{upper}_H",
                            "n_actions_macro": f"{upper}_N_CLASSES" if tabular
                            else f"{upper}_N_ACTIONS",
                            "n_outputs_macro": f"{upper}_N_OUTPUTS",
                            "act": f"{name}_predict" if tabular else f"{name}_act",
                            "names_array": f"{name}_CLASS_NAMES" if tabular
                            else f"{name}_ACTION_NAMES",
                            "table_array": f"{name}_ACTION_TABLE",
                            "tabular": tabular, "param": "x" if tabular else "obs"}
    if kind == "continuous":
        table = program.outputs.table
        data["n_actions"] = len(table)
        data["n_outputs"] = len(table[0]) if table else 0
        data["table_rows"] = ["{" + ", ".join(format_float(v) for v in row) + "}"
                              for row in table]
    elif kind != "regression":
        names = action_names(program)
        data["n_actions"] = len(names)
        data["action_strings"] = [c_string(n) for n in names]
    return data


def emit_c(policy: Policy, program: Program, name: str) -> dict[str, str]:
    """Render ``program`` (resolved, from ``policy``) as ``{name}.h`` and ``{name}.c``.

    Raises:
        DtccError: ``name`` or a used input name cannot be a C identifier here.
    """
    check_identifier(name, "--name", C_RESERVED, "C")
    interface = _interface(program, name)
    generated = frozenset(v for k, v in interface.items() if k.endswith(("_macro", "_array")))
    reserved = C_RESERVED | generated | {interface["act"], interface["guard"],
                                         interface["param"]}
    for i in tree_vars(program.tree):
        check_identifier(program.inputs[i].name, f"task.inputs[{i}].name", reserved, "C")
    local_lines, var_names = _locals(program, reserved, interface["param"])
    used = Used()
    body = nest(program.tree, C_SYNTAX,
                lambda test: c_compare(test, var_names.__getitem__, used),
                _leaf(program, action_names(program)))
    context = {
        "title": c_comment(f"{program.task_id or 'Decision-tree'} policy compiled by dtcc "
                           f"{version()}"),
        "header": f"{name}.h",
        "input_lines": [c_comment(f"{i}  {s.name}: {describe_input(s)}, {_bounds(s)}")
                        for i, s in enumerate(program.inputs)],
        "comment": _comment_block(policy, program),
        "locals": local_lines, "body": body, "uses_obs": bool(local_lines),
        "math": "math" in used.names, "min": "dtcc_min" in used.names,
        "max": "dtcc_max" in used.names,
        **interface,
    }
    env = environment()
    return {f"{name}.h": env.get_template("c/header.h.j2").render(**context),
            f"{name}.c": env.get_template("c/source.c.j2").render(**context)}
