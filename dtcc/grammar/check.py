"""Whole-grammar checks: references, termination, warnings, and the analytic statistics.

These need every rule at once, so they run after parsing; each error names the symbol and
points at the place in the file where a reader can fix it.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable
from collections.abc import Mapping as AbcMapping

import numpy as np

from dtcc.errors import GrammarError
from dtcc.grammar.model import GrammarWarning, Grid, NonTerminal, Rule

__all__ = [
    "DENSE_LIMIT", "check_rules", "expected_codons", "min_codons", "min_depths", "reachable",
    "warnings_for",
]


def check_rules(rules: tuple[Rule, ...], name: str, text: str) -> dict[str, int]:
    """Reject undefined references and rules that never terminate; return minimum depths.

    Raises:
        GrammarError: ``name:line:column: ...`` naming the offending symbol.
    """
    if not rules:
        raise GrammarError(f"{name}:1:1", "no rules: a grammar needs at least one '<name> ::= ...'")
    table = {rule.name: rule for rule in rules}
    lines = text.splitlines()
    undefined = [
        (ref, rule)
        for rule in rules
        for alternative in rule.choices.listed
        for ref in alternative.nonterminals
        if ref.name not in table
    ]
    if undefined:
        same = [(r, u) for r, u in undefined if r.name == undefined[0][0].name]
        ref, user = next(((r, u) for r, u in same if _opens_line(lines, r)), same[0])
        hint = "; is '::=' missing after it?" if _opens_line(lines, ref) else ""
        raise GrammarError(
            f"{name}:{ref.line}:{ref.column}",
            f"undefined nonterminal <{ref.name}> (used in <{user.name}>){hint}",
        )
    depths = min_depths(table)
    endless = [rule for rule in rules if math.isinf(depths[rule.name])]
    if endless:
        first = endless[0]
        also = ", ".join(f"<{r.name}>" for r in endless[1:])
        raise GrammarError(
            f"{name}:{first.line}:{first.column}",
            f"rule <{first.name}> can never terminate: every alternative needs a rule that "
            f"never terminates" + (f" (also {also})" if also else ""),
        )
    return {key: int(value) for key, value in depths.items()}


def _opens_line(lines: list[str], ref: NonTerminal) -> bool:
    """A reference that opens its line is usually a rule head whose ``::=`` went missing."""
    return 0 < ref.line <= len(lines) and not lines[ref.line - 1][: ref.column - 1].strip()


def min_depths(table: AbcMapping[str, Rule]) -> dict[str, float]:
    """Minimum derivation-tree depth of every rule (``inf`` if it can never terminate).

    A terminal-only alternative has depth 1; an alternative is one deeper than its deepest
    reference.
    """
    return _settle(table, lambda rule, values: 1 + max(values, default=0))


def min_codons(table: AbcMapping[str, Rule], consume_unit: bool = True) -> dict[str, float]:
    """Fewest codons a complete derivation of each rule reads (``inf`` if none ends).

    An alternative costs the codon that chose it (none for a unit rule when
    ``consume_unit`` is false) plus the fewest codons of each reference, in full.
    """
    def price(rule: str, values: list[int]) -> int:
        free = not consume_unit and len(table[rule].choices) == 1
        return (0 if free else 1) + sum(values)

    return _settle(table, price)


def _settle(
    table: AbcMapping[str, Rule], price: Callable[[str, list[int]], int]
) -> dict[str, float]:
    """The least ``price`` over each rule's derivations, shortest first.

    Knuth's generalisation of Dijkstra (``price`` never below its arguments): an
    alternative is priced once all its references are settled, so the cost stays
    O(symbols · log) however long the rule chains are.
    """
    best: dict[str, float] = {rule: math.inf for rule in table}
    waiting: list[int] = []  # unsettled references left, per alternative
    owner: list[str] = []
    children: list[tuple[str, ...]] = []
    users: dict[str, list[int]] = {rule: [] for rule in table}
    heap: list[tuple[int, str]] = []
    for rule in table.values():
        terminal_only = any(isinstance(s, Grid) for s in rule.choices.segments)
        for alternative in rule.choices.listed:
            if not alternative.nonterminals:
                terminal_only = True
                continue
            refs = tuple(ref.name for ref in alternative.nonterminals)
            for ref in refs:
                users[ref].append(len(owner))
            waiting.append(len(refs))
            owner.append(rule.name)
            children.append(refs)
        if terminal_only:
            heap.append((price(rule.name, []), rule.name))
    heapq.heapify(heap)
    while heap:
        value, rule_name = heapq.heappop(heap)
        if not math.isinf(best[rule_name]):
            continue
        best[rule_name] = value
        for alt in users[rule_name]:
            waiting[alt] -= 1
            if waiting[alt] == 0:
                total = price(owner[alt], [int(best[ref]) for ref in children[alt]])
                heapq.heappush(heap, (total, owner[alt]))
    return best


def reachable(table: AbcMapping[str, Rule], start: str) -> list[str]:
    """Rules reachable from ``start``, in discovery order (iterative, any grammar depth)."""
    seen, order, todo = {start}, [start], [start]
    while todo:
        rule = table[todo.pop()]
        for alternative in rule.choices.listed:
            for ref in alternative.nonterminals:
                if ref.name not in seen:
                    seen.add(ref.name)
                    order.append(ref.name)
                    todo.append(ref.name)
    return order


def warnings_for(rules: tuple[Rule, ...], name: str) -> tuple[GrammarWarning, ...]:
    """Unused rules and unit productions, in file order."""
    table = {rule.name: rule for rule in rules}
    used = set(reachable(table, rules[0].name))
    found: list[GrammarWarning] = []
    for rule in rules:
        where = f"{name}:{rule.line}:{rule.column}"
        if rule.name not in used:
            found.append(GrammarWarning(
                where, f"rule <{rule.name}> is never used (unreachable from <{rules[0].name}>)",
                "unused",
            ))
        if len(rule.choices) == 1:
            found.append(GrammarWarning(
                where, f"unit production: <{rule.name}> has one alternative, "
                "so expanding it consumes a codon for nothing", "unit",
            ))
    return tuple(found)


DENSE_LIMIT = 400
"""Largest cycle of mutually recursive rules whose expected codon count is solved exactly
(a dense eigenvalue problem, cubic in its size); beyond it the figure is ``nan``."""


def expected_codons(table: AbcMapping[str, Rule], start: str, consume_unit: bool = True) -> float:
    """Expected codons a uniformly random, unbounded genotype uses to derive ``start``.

    Expanding rule r reads one codon and then, on average, ``M[r, s]`` copies of each rule
    s (the mean count of <s> over r's alternatives): a multi-type branching process.  The
    expected total E solves ``E = c + M E``; it is finite exactly when the spectral radius
    of M is below 1, otherwise (e.g. the thesis' critical ``leaf | <if>`` trees) it is inf.
    M is block-triangular over the cycles of mutually recursive rules, so each cycle is
    solved on its own, callees first: a chain of 20 000 rules costs 20 000 tiny solves,
    not one 20 000² matrix.  A cycle of more than ``DENSE_LIMIT`` rules gives ``nan``.
    """
    names = reachable(table, start)
    index = {rule: i for i, rule in enumerate(names)}
    means: list[dict[int, float]] = []
    cost: list[float] = []
    for rule in names:
        choices = table[rule].choices
        counts: dict[int, float] = {}
        for alternative in choices.listed:
            for ref in alternative.nonterminals:
                j = index[ref.name]
                counts[j] = counts.get(j, 0.0) + 1.0
        means.append({j: c / len(choices) for j, c in counts.items()})
        cost.append(0.0 if len(choices) == 1 and not consume_unit else 1.0)
    expected = [math.nan] * len(names)
    for cycle in _components(means):
        values = _solve_cycle(cycle, means, cost, expected)
        for i, value in zip(cycle, values, strict=True):
            expected[i] = value
    return expected[index[start]]


def _solve_cycle(
    cycle: list[int], means: list[dict[int, float]], cost: list[float], expected: list[float]
) -> list[float]:
    """E on one strongly connected set of rules, every rule it calls outside already known."""
    local = {rule: k for k, rule in enumerate(cycle)}
    size = len(cycle)
    rhs = [cost[i] for i in cycle]
    inner: list[tuple[int, int, float]] = []
    for k, i in enumerate(cycle):
        for j, mean in means[i].items():
            if j in local:
                inner.append((k, local[j], mean))
            else:
                rhs[k] += mean * expected[j]
    if not all(math.isfinite(v) for v in rhs):
        worst = math.nan if any(math.isnan(v) for v in rhs) else math.inf
        return [worst] * size  # every rule of a cycle reaches every other
    if not inner:
        return rhs  # one rule that does not call itself: most rules of most grammars
    if size > DENSE_LIMIT:
        return [math.nan] * size
    matrix = np.zeros((size, size))
    for row, col, mean in inner:
        matrix[row, col] = mean
    radius = float(max(abs(np.linalg.eigvals(matrix))))
    if radius >= 1.0 - 1e-9:
        return [math.inf] * size
    return [float(v) for v in np.linalg.solve(np.eye(size) - matrix, rhs)]


def _components(edges: list[dict[int, float]]) -> list[list[int]]:
    """Strongly connected components, callees before callers (Tarjan, without recursion)."""
    order: list[list[int]] = []
    number = [-1] * len(edges)
    low = [0] * len(edges)
    on_stack = [False] * len(edges)
    stack: list[int] = []
    counter = 0
    for root in range(len(edges)):
        if number[root] >= 0:
            continue
        work = [(root, iter(edges[root]))]
        number[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack[root] = True
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
                if low[node] == number[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack[member] = False
                        component.append(member)
                        if member == node:
                            break
                    order.append(component)
            elif number[child] < 0:
                number[child] = low[child] = counter
                counter += 1
                stack.append(child)
                on_stack[child] = True
                work.append((child, iter(edges[child])))
            elif on_stack[child]:
                low[node] = min(low[node], number[child])
    return order
