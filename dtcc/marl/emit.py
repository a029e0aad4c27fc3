"""Emit a team: one Python module, one C source (+ header), one Markdown rule sheet.

The code takes the raw observation and the two game-level counts (live allies, live
enemies) and runs the battlefield feature stage, then the agent's tree; the stage is laid
out by ``templates/team/*`` following ``dtcc.marl.features.reference_features`` line for
line, and each tree is printed with the emitters' own nesting and expression printers, so
the emitted code and the reference agree exactly. The rule sheet is ``dtcc.marl.sheet``'s.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any

from dtcc.emit.common import C_SYNTAX, PYTHON_SYNTAX, environment, nest, version
from dtcc.emit.exprs import Used, c_compare, python_compare
from dtcc.emit.names import C_RESERVED, PYTHON_RESERVED, check_identifier, one_line
from dtcc.errors import DtccError
from dtcc.ir.nodes import Action, Compare, Leaf
from dtcc.marl.sheet import role, rule_sheet
from dtcc.marl.team import Team, resolved_trees

__all__ = ["TARGETS", "render_team", "resolved_trees"]


def _leaf(team: Team, end: str, comment: Callable[[str], str]) -> Callable[[Leaf], list[str]]:
    def leaf(node: Leaf) -> list[str]:
        if not isinstance(node.output, Action):
            raise DtccError("team", f"leaf {node.id} has no fixed action")
        words = team.task.actions[node.output.k][1]
        return [f"return {node.output.k}{end}  {comment(words)}"]
    return leaf


def _x(i: int) -> str:
    return f"x[{i}]"


def _py_test(test: Compare, used: Used) -> str:
    return python_compare(test, _x, used)


def _c_test(test: Compare, used: Used) -> str:
    return c_compare(test, _x, used)


def _trees(team: Team, language: str) -> list[dict[str, Any]]:
    out = []
    for k, (agent, tree) in enumerate(zip(team.agents, resolved_trees(team), strict=True)):
        used = Used()  # orthogonal tests need no helper; other grammars are refused below
        if language == "python":
            body = nest(tree, PYTHON_SYNTAX, partial(_py_test, used=used),
                        _leaf(team, "", lambda w: f"# {one_line(w)}"))
        else:
            body = nest(tree, C_SYNTAX, partial(_c_test, used=used),
                        _leaf(team, ";", lambda w: f"/* {one_line(w)} */"))
        if used.names:
            raise DtccError(f"{agent.name}.tree", "uses helpers (division, min, max) the team "
                            "emitters do not lay out; use an orthogonal grammar")
        out.append({"name": one_line(agent.name), "ident": f"agent_{k}", "body": body,
                    "role": one_line(role(team, k))})
    return out


def _common(team: Team) -> dict[str, Any]:
    t = team.task
    if t.features != "battlefield":
        raise DtccError("team", f"only the battlefield feature stage is emitted, not "
                        f"{t.features!r}")
    return {"title": one_line(f"{t.id} team of {len(t.team)} agents"), "version": version(),
            "n_inputs": t.n_raw, "n_features": len(t.inputs), "n_actions": t.n_actions,
            "n_agents": len(t.team), "shape": "x".join(str(s) for s in t.obs_shape)}


def _python(team: Team, name: str) -> dict[str, str]:
    check_identifier(name, "--name", PYTHON_RESERVED, "Python")
    ctx = {**_common(team), "trees": _trees(team, "python"),
           "agents": repr(tuple(team.task.team)),
           "actions": repr(tuple(a for a, _ in team.task.actions)),
           "features": repr(tuple(s.name for s in team.task.inputs))}
    return {f"{name}.py": environment().get_template("team/module.py.j2").render(**ctx)}


def _c(team: Team, name: str) -> dict[str, str]:
    check_identifier(name, "--name", C_RESERVED, "C")
    prefix = name.upper()
    ctx = {**_common(team), "trees": _trees(team, "c"), "name": name, "prefix": prefix,
           "guard": f"{prefix}_H"}
    env = environment()
    return {f"{name}.h": env.get_template("team/header.h.j2").render(**ctx),
            f"{name}.c": env.get_template("team/source.c.j2").render(**ctx)}


def _markdown(team: Team, name: str) -> dict[str, str]:
    return {f"{name}.md": rule_sheet(team, resolved_trees(team), name)}


TARGETS: dict[str, Callable[[Team, str], dict[str, str]]] = {
    "python": _python, "c": _c, "markdown": _markdown}


def render_team(team: Team, target: str, name: str = "team") -> dict[str, str]:
    """Render ``team`` for ``target``: file name -> text, nothing written."""
    emitter = TARGETS.get(target)
    if emitter is None:
        raise DtccError("--target", f"unknown target {target!r} (known: {', '.join(TARGETS)})")
    return emitter(team, name)
