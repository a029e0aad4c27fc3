"""The team's rule sheet: a section per agent with its rules in Table 6.1/6.2 words.

Each section gives the agent's role in one line (what it mostly does, from its leaves'
test coverage), its rules as nested if/else in words, and a table of its leaves with the
share of the agent's test decisions each took. A test ``x < c`` on a 0/1 feature reads as
"no <feature>" / "<feature>"; on a density it reads with its threshold.
"""

from __future__ import annotations

from collections.abc import Sequence

from dtcc.emit.common import version
from dtcc.emit.markdown import md
from dtcc.ir.nodes import Action, Compare, Const, Leaf, Split, Tree, Var
from dtcc.ir.walk import leaves
from dtcc.marl.team import Team, resolved_trees

__all__ = ["role", "rule_sheet"]

_BINARY = frozenset([*range(12), *range(26, 34)])


def _test(test: Compare, team: Team, yes: bool) -> str:
    label = team.task.inputs[test.left.index].label if isinstance(test.left, Var) else "?"
    if isinstance(test.left, Var) and isinstance(test.right, Const) and test.op == "<" and \
            team.task.features == "battlefield" and test.left.index in _BINARY and \
            0.0 < test.right.value <= 1.0:
        return f"no {label}" if yes else label
    op = test.op if yes else {"<": ">=", "<=": ">", ">": "<=", ">=": "<", "==": "!=",
                              "!=": "=="}[test.op]
    right = f"{test.right.value:g}" if isinstance(test.right, Const) else "…"
    return f"{label} {op} {right}"


def _action(leaf: Leaf, team: Team) -> str:
    return team.task.actions[leaf.output.k][1] if isinstance(leaf.output, Action) else "?"


def _rules(tree: Tree, team: Team) -> list[str]:
    lines: list[str] = []
    stack: list[tuple[Tree, int, str]] = [(tree, 0, "")]
    while stack:
        node, level, head = stack.pop()
        pad = "  " * level
        match node:
            case Leaf():
                lines.append(f"{pad}- {head}**{md(_action(node, team))}** (leaf {node.id})")
            case Split(test=test, then=then, other=other):
                stack.append((other, level, f"otherwise ({md(_test(test, team, False))}): "))
                stack.append((then, level, f"if {md(_test(test, team, True))}: "))
                if head:
                    lines.append(f"{pad}- {head}")
                    stack[-1], stack[-2] = ((then, level + 1, stack[-1][2]),
                                            (other, level + 1, stack[-2][2]))
            case _:
                raise TypeError(f"not a tree node: {type(node).__name__}")
    return lines


def _coverage(team: Team, k: int, tree: Tree) -> dict[int, float]:
    shares = {i: s.coverage for i, s in team.agents[k].leaves.items() if s.coverage is not None}
    return {leaf.id: float(shares.get(leaf.id, 0.0)) for leaf in leaves(tree)}


def _verb(words: str) -> str:
    """``move 1 square left`` -> ``moves 1 square left``; ``no action`` -> ``stays still``."""
    if words == "no action":
        return "stays still"
    head, _, rest = words.partition(" ")
    return f"{head}s {rest}".strip() if head in ("move", "attack") else words


def role(team: Team, k: int, tree: Tree | None = None) -> str:
    """What agent ``k`` mostly does, from its leaves' coverage (or their count)."""
    tree = tree if tree is not None else resolved_trees(team)[k]
    share = _coverage(team, k, tree)
    if not any(share.values()):
        share = {leaf.id: 1.0 for leaf in leaves(tree)}
    total = sum(share.values()) or 1.0
    by_action: dict[str, float] = {}
    for leaf in leaves(tree):
        by_action[_action(leaf, team)] = by_action.get(_action(leaf, team), 0.0) + share[leaf.id]
    moves = {a: v for a, v in by_action.items() if not a.startswith("attack")}
    attacks = sum(v for a, v in by_action.items() if a.startswith("attack"))
    main = max(moves, key=lambda a: moves[a]) if moves else "attacks"
    text = f"mostly {_verb(main)} ({100 * moves.get(main, 0.0) / total:.0f} % of decisions)"
    if attacks > 0:
        return f"{text}; attacks when an enemy is near ({100 * attacks / total:.0f} %)"
    return f"{text}; never attacks"


def rule_sheet(team: Team, trees: Sequence[Tree], name: str) -> str:
    """The whole Markdown sheet."""
    m = team.metrics
    lines = [f"# {md(name)}: {md(team.task.id)} team of {len(team.agents)} agents", "",
             f"Compiled by dtcc {version()} from a dtcc.team/1 file. Inputs are Table 6.1's "
             "features of each agent's raw observation; actions are Table 6.2's.", ""]
    if m:
        lines += [f"Test ({int(m.get('episodes', 0))} episodes): team kills "
                  f"{m.get('kills_mean', 0):.2f} ± {m.get('kills_std', 0):.2f}, agents' mean "
                  f"return {m.get('return_mean', 0):.2f} ± {m.get('return_std', 0):.2f}, "
                  f"completed {100 * m.get('completed_share', 0):.1f} %.", ""]
    for k, (agent, tree) in enumerate(zip(team.agents, trees, strict=True)):
        share = _coverage(team, k, tree)
        lines += [f"## {md(agent.name)}", "", f"Role: {md(role(team, k, tree))}.", "",
                  *_rules(tree, team), "", "| leaf | action | coverage |", "|---|---|---|"]
        lines += [f"| {leaf.id} | {md(_action(leaf, team))} | {100 * share[leaf.id]:.1f} % |"
                  for leaf in leaves(tree)]
        lines.append("")
    return "\n".join(lines)
