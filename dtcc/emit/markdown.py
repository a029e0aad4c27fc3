"""Emit the rule sheet a reviewer signs off: scores, inputs, rules in words, a flowchart.

One rule per leaf, read from the root: ``IF … AND … THEN …`` with each else-path test
spelled as the opposite comparison (footnoted: NaN takes the else branch, which the words
cannot say), the leaf's coverage and visits when known (for a tabular model: the training
rows of each class that reach the leaf), for a continuous policy its action table (units,
the leaves using each slot, their summed coverage), a Mermaid flowchart of the same tree,
and the provenance that lets anyone reproduce it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any, Final

from dtcc.emit.common import DASH, action_names, environment, metric_rows, stage_code, version
from dtcc.emit.deploy import Deployment, Member
from dtcc.emit.names import check_identifier, one_line, visible
from dtcc.emit.prose import Phrase, describe, number, symbols
from dtcc.ir.nodes import Action, Compare, Const, Leaf, Output, Slot, Split, Tree, Value, Var
from dtcc.ir.printers import format_float
from dtcc.ir.program import Program
from dtcc.ir.text import compare_to_text
from dtcc.ir.walk import leaves, splits
from dtcc.metrics import complexity
from dtcc.policy import LeafStats, Policy

__all__ = ["emit_markdown", "emit_staged_markdown", "md", "mermaid_label"]

_KIND_WORDS: Final = {"discrete": "discrete-action", "continuous": "continuous-action",
                      "classes": "classification", "regression": "regression"}
_MD_SPECIAL: Final = re.compile(r"([\\`*_\[\]<>|#&])")
_MERMAID: Final = {'"': "#quot;", "#": "#35;", "<": "#lt;", ">": "#gt;", "&": "#amp;",
                   "|": "#124;"}


def md(text: str) -> str:
    """User text (labels, units, names) escaped so Markdown shows it literally, on one line."""
    return _MD_SPECIAL.sub(r"\\\1", visible(" ".join(text.split())))


def mermaid_label(text: str) -> str:
    """Text for a quoted Mermaid node label: entity codes for ``" # < > & |``."""
    return "".join(_MERMAID.get(c, c) for c in visible(" ".join(text.split())))


def _code(text: str) -> str:
    """An inline code span that survives backticks inside ``text``."""
    fence = "`" * (max((len(m) for m in re.findall(r"`+", text)), default=0) + 1)
    pad = " " if text.startswith("`") or text.endswith("`") else ""
    return f"{fence}{pad}{text}{pad}{fence}"


def _components(program: Program, esc: Any) -> tuple[list[str], list[str]]:
    """Names (``output i`` where the task has none) and units of the continuous components."""
    outputs = program.outputs
    width = len(outputs.table[0]) if outputs.table else 0
    names = [str(esc(outputs.names[j].replace("_", " "))) if j < len(outputs.names)
             and outputs.names[j].strip() else f"output {j}" for j in range(width)]
    units = [str(esc(outputs.units[j])) if j < len(outputs.units) else "" for j in range(width)]
    return names, units


def _slot_suffix(output: Output) -> str:
    """`` (slot k)`` after a continuous leaf's action, outside the bold words."""
    return f" (slot {output.k})" if isinstance(output, Slot) else ""


def _output_words(output: Output, program: Program, esc: Any) -> str:
    match output:
        case Action(k=k):
            # Identifiers such as push_left read as words in prose: "push left".
            return str(esc(action_names(program)[k].replace("_", " ")))
        case Slot(k=k):
            names, units = _components(program, esc)
            return ", ".join(f"{name} = {number(v)}" + (f" {unit}" if unit else "")
                             for name, unit, v in zip(names, units, program.outputs.table[k],
                                                      strict=True))
        case Value(v=v):
            return f"value {number(v)}"
        case _:
            raise TypeError(f"not a resolved leaf output: {type(output).__name__}")


def _table_stats(stats: LeafStats, program: Program) -> str:
    """A tabular leaf: the training rows it holds, per class (or their mean target)."""
    rows = sum(stats.visits)
    share = f" ({number(100.0 * stats.coverage)} %)" if stats.coverage is not None else ""
    head = f"{rows:,} training rows{share}".replace(",", " ")
    if program.outputs.kind == "regression":
        mean = f", mean target {number(stats.q[0])}" if stats.q and rows else ""
        return f" — {head}{mean}"
    names = action_names(program)
    counts = ", ".join(f"{md(names[k])} {n}" for k, n in enumerate(stats.visits)
                       if k < len(names))
    return f" — {head}: {counts}"


def _stats(stats: LeafStats | None, program: Program) -> str:
    if stats is None:
        return ""
    if program.task_kind == "tabular" and stats.visits:
        return _table_stats(stats, program)
    parts = []
    if stats.coverage is not None:
        parts.append(f"covers {number(100.0 * stats.coverage)} % of visited states")
    if stats.visits:
        parts.append(f"{sum(stats.visits):,} visits".replace(",", " "))
    return f" — {', '.join(parts)}" if parts else ""


def _rules(policy: Policy, program: Program, phrases: dict[Compare, Phrase]) -> list[str]:
    """One line per leaf in pre-order, iteratively (deep trees)."""
    lines: list[str] = []
    stack: list[tuple[Tree, list[str], bool]] = [(program.tree, [], False)]
    while stack:
        node, path, footnote = stack.pop()
        match node:
            case Leaf(id=leaf_id, output=output):
                cond = "IF " + " AND ".join(path) if path else "ALWAYS"
                mark = "[^nan]" if footnote else ""
                then = _output_words(output, program, md)
                stats = _stats(policy.leaves.get(leaf_id), program)
                lines.append(f"{len(lines) + 1}. {cond} THEN **{then}**{mark}"
                             f"{_slot_suffix(output)} (leaf {leaf_id}){stats}")
            case Split(then=then, other=other):
                phrase = phrases[node.test]
                stack.append((other, [*path, phrase.no], footnote or not phrase.exact_else))
                stack.append((then, [*path, phrase.yes], footnote))
            case _:
                raise TypeError(f"not a tree node: {type(node).__name__}")
    return lines


def _mermaid(program: Program) -> list[str]:
    """``flowchart TD`` lines: decisions as rhombi, leaves as boxes, yes/no edges."""
    lines: list[str] = []
    counter = 0
    stack: list[tuple[Tree, str]] = [(program.tree, "n0")]
    while stack:
        node, node_id = stack.pop()
        match node:
            case Leaf(id=leaf_id, output=output):
                words = _output_words(output, program, str) + _slot_suffix(output)
                text = mermaid_label(f"{words} (leaf {leaf_id})")
                lines.append(f'    {node_id}["{text}"]')
            case Split(test=test, then=then, other=other):
                label = mermaid_label(describe(test, program, str).yes)
                lines.append(f'    {node_id}{{"{label}"}}')
                then_id, other_id = f"n{counter + 1}", f"n{counter + 2}"
                counter += 2
                lines.append(f"    {node_id} -->|yes| {then_id}")
                lines.append(f"    {node_id} -->|no| {other_id}")
                stack.extend(((other, other_id), (then, then_id)))
            case _:
                raise TypeError(f"not a tree node: {type(node).__name__}")
    return lines


def _bound(value: float) -> str:
    """An input bound, exact (it is the task's own number), with the rules' true minus."""
    if math.isinf(value):
        return "∞" if value > 0 else "−∞"
    text = format_float(value)
    return "−" + text[1:] if text.startswith("-") else text


def _legend(program: Program) -> list[list[str]]:
    syms = symbols(program.inputs)
    return [[str(i), _code(s.name), md(s.label) or DASH, md(syms[i]), md(s.unit) or DASH,
             f"{_bound(s.low)} … {_bound(s.high)}"]
            for i, s in enumerate(program.inputs)]


def _provenance(policy: Policy) -> list[tuple[str, str]]:
    p = policy.provenance

    def code(key: str) -> str:
        # GFM splits table cells at "|" even inside code spans, unless it is escaped.
        value = p.get(key)
        if value is None or value == "":
            return DASH
        if isinstance(value, list | tuple):
            text = ", ".join(_code(one_line(str(v))) for v in value) if value else "none"
        else:
            text = _code(one_line(str(value)))
        return text.replace("|", "\\|")

    return [("grammar", code("grammar")), ("grammar sha256", code("grammar_sha256")),
            ("seed", code("seed")), ("generation", code("generation")),
            ("passes", code("passes")), ("command", code("command")),
            ("evolved with dtcc", code("dtcc_version")), ("rule sheet by dtcc", _code(version()))]


def _header(name: str, unit: str) -> str:
    """``name [unit]`` (escaped text); a unit such as ``^nan`` must not read as a footnote."""
    if not unit:
        return name
    guard = "\\" if unit.startswith("^") else ""
    return f"{name} [{guard}{unit}]"


def _share(policy: Policy, used: list[int]) -> str:
    """Summed coverage of ``used``; ``≥`` when some of them have none recorded."""
    known = [c for leaf_id in used if (stats := policy.leaves.get(leaf_id)) is not None
             and (c := stats.coverage) is not None]
    if not known:
        return DASH
    bound = "" if len(known) == len(used) else "≥ "
    return f"{bound}{number(100.0 * math.fsum(known))} %"


def _actions(policy: Policy, program: Program) -> dict[str, Any] | None:
    """The continuous action table: every slot, its components, the leaves that use it."""
    if program.outputs.kind != "continuous":
        return None
    names, units = _components(program, md)
    users: dict[int, list[int]] = {}
    for leaf in leaves(program.tree):
        if isinstance(leaf.output, Slot):
            users.setdefault(leaf.output.k, []).append(leaf.id)
    rows = []
    for k, row in enumerate(program.outputs.table):
        used = sorted(users.get(k, []))
        rows.append([str(k), *(number(v) for v in row),
                     ", ".join(map(str, used)) or DASH, _share(policy, used)])
    header = ["slot", *(_header(n, u) for n, u in zip(names, units, strict=True)),
              "used by leaves", "coverage"]
    return {"header": header, "rows": rows}


def _review(policy: Policy) -> dict[str, Any] | None:
    """What the review tools recorded in the policy file (noise, horizon, rounding), if any."""
    metrics, rounded = policy.metrics, policy.provenance.get("rounded") or []
    figures = metrics.get("figures") or {}
    noise = [[number(p["sigma"]), number(p["mean"]), number(p.get("std") or 0.0),
              DASH if p.get("solved_share") is None else number(p["solved_share"])]
             for p in metrics.get("robustness") or []]
    long = metrics.get("horizon")
    horizon = (f"over {long.get('episodes') or '?'} episodes of up to {long['steps']} steps, "
               f"mean return {number(long['mean'])}"
               + (f", worst {number(long['min'])}" if long.get("min") is not None else "")
               if long else "")
    rows = [[md(r.get("where") or DASH), _code(repr(float(r["from"]))),
             _code(repr(float(r["to"])))] for r in rounded]
    regions = _link(figures.get("regions"))
    if not (noise or horizon or rows or regions):
        return None
    return {"noise": noise, "noise_figure": _link(figures.get("noise")), "horizon": horizon,
            "horizon_figure": _link(figures.get("horizon")), "rounded": rows,
            "regions": regions}


def _link(path: str | None) -> str:
    """A figure's file name as a link target: the PNG is kept next to the rule sheet."""
    if not path:
        return ""
    path = Path(path).name
    return path.replace(" ", "%20").replace("(", "%28").replace(")", "%29")


def emit_markdown(policy: Policy, program: Program, name: str) -> dict[str, str]:
    """Render the rule sheet of ``program`` (resolved, from ``policy``) as ``{name}.md``.

    Raises:
        DtccError: ``name`` is not an identifier (it names a file; no paths sneak in).
    """
    check_identifier(name, "--name", frozenset(), "Markdown")
    phrases = {split.test: describe(split.test, program, md) for split in splits(program.tree)}
    context = {
        "title": md(program.task_id or "decision-tree policy"),
        "kind": _KIND_WORDS.get(program.outputs.kind, program.outputs.kind),
        "feature_note": stage_code(program).sheet_note,
        "name": md(name),
        "metrics": [(label, value) for label, value in metric_rows(policy, program)],
        "legend": _legend(program),
        "actions": _actions(policy, program),
        "rules": _rules(policy, program, phrases),
        "footnote": any(not p.exact_else for p in phrases.values()),
        "mermaid": _mermaid(program),
        "provenance": _provenance(policy),
        "review": _review(policy),
    }
    text = environment().get_template("markdown/rulesheet.md.j2").render(**context)
    return {f"{name}.md": text}


# --- a stage with templates of its own: a vision pipeline, a team ---------------------------


def _phrase(test: Compare, program: Program, binary: frozenset[int]) -> str:
    """A test in words: a 0/1 input's ``x < c`` (0 < c <= 1) reads "no <label>"."""
    if isinstance(test.left, Var) and isinstance(test.right, Const) and test.op == "<" and \
            test.left.index in binary and 0.0 < test.right.value <= 1.0:
        spec = program.inputs[test.left.index]
        return f"no {md(spec.label or spec.name)}"
    return _code(compare_to_text(test, [s.name for s in program.inputs]))


def _words(member: Member, binary: frozenset[int], words: Callable[[int], str]) -> list[str]:
    """The tree as nested if/otherwise bullets, iteratively (deep trees)."""
    program = member.policy.program
    lines: list[str] = []
    stack: list[str | tuple[Tree, int]] = [(program.tree, 0)]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            lines.append(item)
            continue
        node, level = item
        pad = "  " * level
        match node:
            case Leaf(output=Action(k=k)):
                lines.append(f"{pad}- do **{md(words(k))}** (action {k}), leaf {node.id}")
            case Split(test=test, then=then, other=other):
                lines.append(f"{pad}- if {_phrase(test, program, binary)}:")
                stack.extend([(other, level + 1), f"{pad}- otherwise:", (then, level + 1)])
            case _:
                raise TypeError(f"not a resolved tree node: {type(node).__name__}")
    return lines


def _leaf_table(member: Member, words: Callable[[int], str]) -> list[str]:
    program = member.policy.program
    rows = ["| leaf | action | coverage |", "|---|---|---|"]
    for leaf in leaves(program.tree):
        stats = member.policy.leaves.get(leaf.id)
        share = DASH if stats is None or stats.coverage is None else \
            f"{100 * stats.coverage:.1f} %"
        action = md(words(leaf.output.k)) if isinstance(leaf.output, Action) else DASH
        rows.append(f"| {leaf.id} | {action} | {share} |")
    return rows


def emit_staged_markdown(deployment: Deployment, name: str) -> dict[str, str]:
    """The rule sheet of a deployment whose stage has templates of its own, ``{name}.md``.

    Raises:
        DtccError: ``name`` is not an identifier, or the stage cannot run on the trees.
    """
    check_identifier(name, "--name", frozenset(), "Markdown")
    block = deployment.block()
    stage = deployment.feature_stage()
    lines = [f"# {md(name)}: {md(deployment.title)}", "",
             f"Compiled by dtcc {version()} from {deployment.source}. {block.sheet_intro}", ""]
    rows = list(deployment.metric_rows)
    if not deployment.team:
        tree = deployment.members[0].policy.program.tree
        rows.append(("complexity M of the tree", f"{round(complexity(tree), 2)}"))
    if rows:
        lines += ["| figure | value |", "|---|---|",
                  *(f"| {md(label)} | {md(value)} |" for label, value in rows), ""]
    for member in deployment.members:
        program = member.policy.program
        if deployment.team:
            lines += [f"## {md(member.name)}", ""]
            if member.role:
                lines += [f"Role: {md(member.role)}.", ""]
            lines += [f"Complexity M of its tree: {round(complexity(program.tree), 2)}.", ""]
        else:
            lines += stage.sheet(program.tree, program.task_id, deployment.params)
            lines += ["## The decision tree in words", "",
                      *(f"- `{s.name}`: {md(s.label)}" for s in program.inputs), ""]
        lines += [*_words(member, block.binary, deployment.words), "",
                  *_leaf_table(member, deployment.words), ""]
    return {f"{name}.md": "\n".join(lines)}
