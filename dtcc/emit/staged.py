"""Python and C99 of a deployment whose stage has templates of its own (``StageBlock``).

The layout is one per target (``templates/python/staged.py.j2``, ``templates/c/staged.*``):
the stage's own template (``templates/stages/<stage>.*``) computes the tree inputs from the
raw input exactly as the stage's reference does, then one function per tree reads them
(printed with the same nesting and expression printers as every policy), and ``act`` runs
the stage and the tree (a team's ``act`` takes the agent first). Every string is computed
here; the templates only lay it out.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from dtcc.emit.common import C_SYNTAX, PYTHON_SYNTAX, Syntax, environment, nest, version
from dtcc.emit.deploy import Deployment, Member
from dtcc.emit.exprs import Used, c_compare, python_compare
from dtcc.emit.names import C_RESERVED, PYTHON_RESERVED, c_comment, check_identifier, one_line
from dtcc.errors import DtccError
from dtcc.ir.features import StageBlock
from dtcc.ir.nodes import Action, Compare, Leaf
from dtcc.ir.program import Program
from dtcc.ir.text import to_text
from dtcc.ir.walk import tree_vars

__all__ = ["emit_staged_c", "emit_staged_python"]

Printer = Callable[[Compare, Callable[[int], str], Used], str]


def _ident(deployment: Deployment, k: int) -> str:
    return f"agent_{k}" if deployment.team else "decide"


def _leaf(words: Callable[[int], str], end: str,
          comment: Callable[[str], str]) -> Callable[[Leaf], list[str]]:
    def leaf(node: Leaf) -> list[str]:
        if not isinstance(node.output, Action):
            raise DtccError("tree", f"leaf {node.id} has no fixed action")
        return [f"return {node.output.k}{end}  {comment(words(node.output.k))}"]
    return leaf


def _tree(deployment: Deployment, k: int, member: Member, language: str) -> dict[str, Any]:
    """One tree function's parts: its locals, its body, the words above it."""
    program: Program = member.policy.program
    names = [s.name for s in program.inputs]
    python = language == "python"
    reserved = (PYTHON_RESERVED if python else C_RESERVED) | {"x", _ident(deployment, k)}
    read = sorted(tree_vars(program.tree))
    for i in read:
        check_identifier(names[i], f"task.inputs[{i}].name", reserved,
                         "Python" if python else "C")
    used = Used()
    syntax: Syntax = PYTHON_SYNTAX if python else C_SYNTAX
    printer: Printer = python_compare if python else c_compare
    if python:
        local = [f"{names[i]} = float(x[{i}])  # {one_line(program.inputs[i].label)}"
                 for i in read]
        leaf = _leaf(deployment.words, "", lambda w: f"# {one_line(w)}")
    else:
        local = [f"const double {names[i]} = (double)x[{i}]; "
                 f"/* {c_comment(program.inputs[i].label)} */" for i in read]
        leaf = _leaf(deployment.words, ";", lambda w: f"/* {c_comment(w)} */")
    body = nest(program.tree, syntax, lambda test: printer(test, names.__getitem__, used), leaf)
    if used.names:
        raise DtccError(f"{member.name}.tree", "uses helpers (division, min, max) the staged "
                        "emitters do not lay out; use an orthogonal or comparison grammar")
    head = f"{member.name}: {member.role}" if member.role else "The tree: its inputs -> action."
    rules = to_text(program.tree, indent=True, names=names).splitlines()
    return {"ident": _ident(deployment, k), "head": one_line(head) if python
            else c_comment(head), "rules": [_in_docstring(r) for r in rules] if python
            else [_c_rule(r) for r in rules], "locals": local, "body": body}


def _c_rule(line: str) -> str:
    """A DSL line inside a C comment, its indentation kept."""
    body = line.lstrip(" ")
    return line[: len(line) - len(body)] + c_comment(body)


def _in_docstring(line: str) -> str:
    return line.replace("\\", "\\\\").replace('"""', '\\"\\"\\"')


def _context(deployment: Deployment, block: StageBlock, name: str,
             language: str) -> dict[str, Any]:
    first = deployment.members[0].policy.program
    prefix = name.upper()
    return {**block.context, "name": name, "prefix": prefix, "guard": f"{prefix}_H",
            "title": one_line(deployment.title), "version": version(),
            "source": deployment.source, "doc": list(block.doc), "team": deployment.team,
            "stage_python": f"{block.template}.py.j2", "stage_h": f"{block.template}.h.j2",
            "stage_c": f"{block.template}.c.j2", "params": block.python_params,
            "c_params": block.c_params.format(prefix=prefix), "c_args": block.c_args,
            "c_feature": block.c_feature, "c_count": f"{prefix}_{block.c_count}",
            "n_features": len(first.inputs), "n_actions": first.outputs.count,
            "n_agents": len(deployment.members),
            "agents": repr(tuple(m.name for m in deployment.members)),
            "actions": repr(tuple(first.outputs.names)),
            "inputs": repr(tuple(s.name for s in first.inputs)),
            "trees": [_tree(deployment, k, m, language)
                      for k, m in enumerate(deployment.members)]}


def emit_staged_python(deployment: Deployment, name: str) -> dict[str, str]:
    """``{name}.py``: standard library only; ``features(...)`` and ``act(...)``."""
    check_identifier(name, "--name", PYTHON_RESERVED, "Python")
    block = deployment.block()
    ctx = _context(deployment, block, name, "python")
    return {f"{name}.py": environment().get_template("python/staged.py.j2").render(**ctx)}


def emit_staged_c(deployment: Deployment, name: str) -> dict[str, str]:
    """``{name}.h`` and ``{name}.c``: ``NAME_features(...)`` and ``NAME_act(...)``."""
    check_identifier(name, "--name", C_RESERVED, "C")
    block = deployment.block()
    ctx = _context(deployment, block, name, "c")
    env = environment()
    return {f"{name}.h": env.get_template("c/staged.h.j2").render(**ctx),
            f"{name}.c": env.get_template("c/staged.c.j2").render(**ctx)}
