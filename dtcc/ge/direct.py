"""Genotype → typed IR tree in one derivation walk, with the phenotype text as a by-product.

With the native backend a fitness evaluation costs less than reading its phenotype: a
1024-codon CartPole phenotype is ~50 nested splits of text that ``dtcc.ir.parse`` tokenises
and reads again for every individual. Yet the grammar already says where each split starts
and ends. This builder walks the same leftmost derivation as ``Grammar.map`` (sharing its
codon cursor, so codons are read identically) and builds the splits itself; only each
split's *test* is derived as text and read by ``dtcc.ir.parse``, through a cache, because
tests repeat across a population and its offspring far more than whole trees do.

It applies when the grammar's tree rules have the thesis' shape, i.e. every alternative of
a rule reached in tree position is one of

* ``<other tree rule>`` alone;
* ``if <test rule> then <tree rule> else <tree rule>`` (whitespace around the keywords);
* terminal text that reads as one leaf (``leaf``, ``action(2)``, ...).

For any other grammar ``DirectMapper.of`` returns None and callers keep the text path. Where
it applies, the tree is exactly what ``dtcc.ir.parse`` gives for the phenotype text (the
test texts are read in the context that the parser would read them in, with the same checks);
anything unusual (a test that does not read, a tree nested too deep) returns the text with
no tree, so the text path produces its usual result or message. ``tests/ge/test_direct.py``
compares the two on random and mutated genotypes of every shipped grammar.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np

from dtcc.errors import DtccError
from dtcc.grammar import Grammar
from dtcc.grammar.mapping import Cursor
from dtcc.grammar.model import Alternative, Listed, NonTerminal, Terminal
from dtcc.ir.limits import MAX_SPLIT_DEPTH
from dtcc.ir.nodes import Compare, Leaf, Output, Split, Tree, checked_leaf, checked_split
from dtcc.ir.parse import parse
from dtcc.ir.program import Signature

__all__ = ["LEAF", "PASS", "SPLIT", "DirectMapper"]

_IF: Final = re.compile(r"\s*if\s+")
_THEN: Final = re.compile(r"\s+then\s+")
_ELSE: Final = re.compile(r"\s+else\s+")
_CACHE_LIMIT: Final = 200_000


@dataclass(frozen=True, slots=True)
class _Pass:
    """``<rule>`` alone: the derivation continues in another tree rule."""

    rule: int


@dataclass(frozen=True, slots=True)
class _If:
    """``if <test> then <then> else <other>``, with the terminal texts as written."""

    lead: str
    test: int
    then_text: str
    then: int
    else_text: str
    other: int


@dataclass(frozen=True, slots=True)
class _Leaf:
    """Terminal text that reads as one leaf: its output (the id comes from its position)."""

    text: str
    output: Output


_Plan = _Pass | _If | _Leaf


class DirectMapper:
    """Builds the tree of a genotype directly for grammars of the thesis' shape."""

    def __init__(self, grammar: Grammar, task: Signature,
                 plans: dict[int, tuple[_Plan, ...]]) -> None:
        self.grammar, self.task, self.plans = grammar, task, plans
        self.start = list(grammar.rules).index(grammar.start)
        self._tests: dict[str, Compare | None] = {}
        self._shapes = {plan.test: _shape(grammar, plan.test) for rule in plans.values()
                        for plan in rule if isinstance(plan, _If)}
        self._chosen: dict[tuple[int, ...], tuple[str, Compare | None]] = {}
        self._kinds = {rule: tuple((_step(plan), plan) for plan in alternatives)
                       for rule, alternatives in plans.items()}
        sizes = grammar.compiled.sizes
        self._reads = {rule: None if shape is None else _reads(shape, sizes)
                       for rule, shape in self._shapes.items()}

    @staticmethod
    def of(grammar: Grammar, task: Signature) -> DirectMapper | None:
        """The builder for ``grammar``, or None when its tree rules have another shape."""
        index = {name: i for i, name in enumerate(grammar.rules)}
        rules = list(grammar.rules.values())
        plans: dict[int, tuple[_Plan, ...]] = {}
        todo = [index[grammar.start]]
        while todo:
            rule = todo.pop()
            if rule in plans:
                continue
            segments = rules[rule].choices.segments
            if not all(isinstance(s, Listed) for s in segments):
                return None  # a numeric grid in tree position
            alternatives = [a for s in segments if isinstance(s, Listed) for a in s.alternatives]
            rule_plans = [_plan(a, index, task) for a in alternatives]
            if any(p is None for p in rule_plans):
                return None
            plans[rule] = tuple(p for p in rule_plans if p is not None)
            for p in plans[rule]:
                if isinstance(p, _Pass):
                    todo.append(p.rule)
                elif isinstance(p, _If):
                    todo += [p.then, p.other]
        return DirectMapper(grammar, task, plans)

    def __call__(self, genotype: Sequence[int] | np.ndarray,
                 max_wraps: int = 0) -> tuple[str, Tree | None] | None:
        """Phenotype text and tree; None when the genotype runs out (as ``Grammar.map``).

        The tree is None where this builder defers to the text path (see the module doc).
        No whole-tree check runs: ``typecheck`` is local to leaves and tests, which were
        checked when the plan and the test cache were made, and ``check_depth``'s nesting
        limit is counted during the walk.
        """
        cursor = Cursor(genotype, max_wraps)
        out: list[str] = []
        built = self._derive(cursor, out)
        if built is _RAN_OUT:
            return None
        if built is _DEFER:
            mapped = self.grammar.map(genotype, max_wraps)
            return None if mapped is None else (mapped.phenotype, None)
        text = "".join(out)
        return text, (built if isinstance(built, Leaf | Split) else None)

    def _derive(self, cursor: Cursor, out: list[str]) -> Tree | object:
        """The tree, its terminals appended to ``out``; or ``_RAN_OUT``, ``_DEFER``, ``_DEEP``.

        ``todo`` holds what is left of the leftmost derivation: tree rules to expand (with
        the number of splits above them), terminal text to emit, and splits to assemble from
        the two subtrees last built. The tree rules' codons are read here with
        ``Cursor.choose``'s rule spelled out on local variables (it runs for every node of
        every individual); the cursor is brought up to date before a test reads from it.
        """
        plans, codons = self._kinds, cursor.codons
        size, at, wraps, used = len(codons), cursor.at, cursor.wraps, cursor.used
        todo: list[tuple[int, object, int]] = [(_TREE, self.start, 0)]
        built: list[Tree] = []
        leaves, deep = 0, False
        while todo:
            kind, item, level = todo.pop()
            if kind == _EMIT:
                out.append(item)  # type: ignore[arg-type]
                continue
            if kind == _JOIN:
                other, then = built.pop(), built.pop()
                built.append(checked_split(item, then, other))  # type: ignore[arg-type]
                continue
            choices = plans[item]  # type: ignore[index]
            if at == size:  # Cursor.choose: restart, or run out
                if wraps >= cursor.max_wraps or not size:
                    return _RAN_OUT
                wraps, at = wraps + 1, 0
            step, plan = choices[codons[at] % len(choices)]
            at, used = at + 1, used + 1
            if step == _PASS:
                todo.append((_TREE, plan.rule, level))  # type: ignore[union-attr]
            elif step == _LEAF:
                out.append(plan.text)  # type: ignore[union-attr]
                built.append(checked_leaf(leaves, plan.output))  # type: ignore[union-attr]
                leaves += 1
            else:
                out.append(plan.lead)  # type: ignore[union-attr]
                quick = self._quick_test(plan.test, codons, at)  # type: ignore[union-attr]
                test: Compare | object | None
                if quick is not None:
                    (text, test), start = quick
                    out.append(text)
                    used, at = used + start - at, start
                else:
                    cursor.at, cursor.wraps, cursor.used = at, wraps, used
                    test = self._read_test(plan.test, cursor, out)  # type: ignore[union-attr]
                    at, wraps, used = cursor.at, cursor.wraps, cursor.used
                if test is None or test is _RAN_OUT:
                    return _DEFER if test is None else _RAN_OUT
                deep = deep or level + 1 > MAX_SPLIT_DEPTH
                todo += [(_JOIN, test, 0), (_TREE, plan.other, level + 1),  # type: ignore[union-attr]
                         (_EMIT, plan.else_text, 0), (_TREE, plan.then, level + 1),  # type: ignore[union-attr]
                         (_EMIT, plan.then_text, 0)]  # type: ignore[union-attr]
        cursor.at, cursor.wraps, cursor.used = at, wraps, used
        return _DEEP if deep else built[0]

    def steps(self) -> tuple[dict[int, tuple[tuple[int, int, int, int], ...]], tuple[Output, ...]]:
        """The tree rules as integers, for a walker compiled elsewhere (``dtcc.rl.native``).

        Per tree rule, per alternative ``(kind, a, b, c)``: ``(PASS, rule, 0, 0)``,
        ``(LEAF, output index, 0, 0)`` or ``(SPLIT, test rule, then rule, other rule)``;
        and the distinct leaf outputs the indices name.
        """
        outputs: list[Output] = []
        steps: dict[int, tuple[tuple[int, int, int, int], ...]] = {}
        for rule, alternatives in self._kinds.items():
            row = []
            for kind, plan in alternatives:
                if isinstance(plan, _Pass):
                    row.append((kind, plan.rule, 0, 0))
                elif isinstance(plan, _Leaf):
                    if plan.output not in outputs:
                        outputs.append(plan.output)
                    row.append((kind, outputs.index(plan.output), 0, 0))
                else:
                    row.append((kind, plan.test, plan.then, plan.other))
            steps[rule] = tuple(row)
        return steps, tuple(outputs)

    def test_picks(self, rule: int) -> tuple[tuple[int, ...], ...] | None:
        """A flat test rule's choice counts per alternative (None: not flat, see ``_shape``)."""
        reads = self._reads.get(rule)
        return None if reads is None else reads[0]

    def test(self, rule: int, k: int, picks: Sequence[int]) -> Compare | None:
        """The test a flat test rule's alternative ``k`` spells with ``picks`` (cached)."""
        shape = self._shapes[rule]
        assert shape is not None
        return self._lookup((rule, k, *picks), shape[k])[1]

    def _read_test(self, rule: int, cursor: Cursor, out: list[str]) -> Compare | object | None:
        """Derive a split's test: its Compare (None: it does not read; or ``_RAN_OUT``).

        A test rule whose alternatives only hold terminal-only rules (``<comp_op>(x[0],
        <const_x>)``) is read as its tuple of choices, looked up before any text is made;
        others derive as text through ``Compiled.expand``. Both read codons in the same
        leftmost order.
        """
        shape = self._shapes[rule]
        if shape is None:
            start = len(out)
            if not self.grammar.compiled.expand(rule, cursor, out):
                return _RAN_OUT
            return self._test("".join(out[start:]))
        sizes = self.grammar.compiled.sizes
        k = cursor.choose(len(shape))
        if k is None:
            return _RAN_OUT
        key = [rule, k]
        for item in shape[k]:
            if item.__class__ is int:
                j = cursor.choose(sizes[item])  # type: ignore[index]
                if j is None:
                    return _RAN_OUT
                key.append(j)
        hit = self._lookup(tuple(key), shape[k])
        out.append(hit[0])
        return hit[1]

    def _quick_test(self, rule: int, codons: Sequence[int],
                    at: int) -> tuple[tuple[str, Compare | None], int] | None:
        """``_read_test`` of a flat test rule read from ``codons[at:]`` with no restart.

        The same codons, choices and cache as ``_read_test``; None when the rule is not
        flat or the genotype could end (or restart) inside the test, for ``_read_test``.
        """
        reads = self._reads[rule]
        if reads is None or at + reads[1] > len(codons):
            return None
        alternatives = reads[0]
        k = codons[at] % len(alternatives)
        key = [rule, k]
        for j, size in enumerate(alternatives[k], at + 1):
            key.append(codons[j] % size)
        return self._lookup(tuple(key), self._shapes[rule][k]), at + 1 + len(alternatives[k])  # type: ignore[index]

    def _lookup(self, chosen: tuple[int, ...],
                items: tuple[int | str, ...]) -> tuple[str, Compare | None]:
        """The text and test of a flat test's choices (rule, alternative, picks), cached."""
        hit = self._chosen.get(chosen)
        if hit is None:
            hit = self._spell(items, chosen[2:])
            if len(self._chosen) > _CACHE_LIMIT:
                self._chosen.clear()
            self._chosen[chosen] = hit
        return hit

    def _spell(self, items: tuple[int | str, ...],
               picks: tuple[int, ...]) -> tuple[str, Compare | None]:
        """The text and test of one alternative of a flat test rule with these choices."""
        tables, parts, at = self.grammar.compiled.tables, [], 0
        for item in items:
            if isinstance(item, int):
                parts.append(tables[item][picks[at]][0])
                at += 1
            else:
                parts.append(item)
        text = "".join(parts)
        return text, self._test(text)

    def _test(self, text: str) -> Compare | None:
        """The test a condition text reads as, in the context a split gives it (cached)."""
        tests = self._tests
        if text in tests:
            return tests[text]
        try:
            tree = parse(f"if {text} then leaf else leaf", self.task)
            test: Compare | None = tree.test if isinstance(tree, Split) else None
        except DtccError:
            test = None
        if len(tests) > _CACHE_LIMIT:
            tests.clear()
        tests[text] = test
        return test


_TREE, _EMIT, _JOIN = 0, 1, 2
PASS, LEAF, SPLIT = 0, 1, 2
"""The step kinds of ``DirectMapper.steps`` (also what ``_derive`` compares)."""
_PASS, _LEAF, _SPLIT = PASS, LEAF, SPLIT


def _reads(shape: tuple[tuple[int | str, ...], ...],
           sizes: Sequence[int]) -> tuple[tuple[tuple[int, ...], ...], int]:
    """A flat test rule's choice counts per alternative, and the most codons one reads."""
    counts = tuple(tuple(sizes[item] for item in items if isinstance(item, int))
                   for items in shape)
    return counts, 1 + max(len(c) for c in counts)


def _step(plan: _Plan) -> int:
    """The plan's kind as a small int (``_derive`` compares ints, not classes)."""
    return _PASS if isinstance(plan, _Pass) else _LEAF if isinstance(plan, _Leaf) else _SPLIT
_RAN_OUT: Final = object()
_DEFER: Final = object()
_DEEP: Final = object()


def _shape(grammar: Grammar, rule: int) -> tuple[tuple[int | str, ...], ...] | None:
    """A test rule's alternatives as terminal texts and rule ids, or None.

    None unless each rule its alternatives name has terminal-only alternatives, so that
    one codon picks that rule's whole text.
    """
    rules = list(grammar.rules.values())
    index = {r.name: i for i, r in enumerate(rules)}
    segments = rules[rule].choices.segments
    if not all(isinstance(seg, Listed) for seg in segments):
        return None
    shape = []
    for alternative in (a for seg in segments if isinstance(seg, Listed) for a in seg.alternatives):
        for ref in alternative.nonterminals:
            named = rules[index[ref.name]].choices.segments
            if any(isinstance(seg, Listed) and any(a.nonterminals for a in seg.alternatives)
                   for seg in named):
                return None
        shape.append(tuple(index[x.name] if isinstance(x, NonTerminal) else x.text
                           for x in alternative.symbols))
    return tuple(shape)


def _plan(alternative: Alternative, index: dict[str, int], task: Signature) -> _Plan | None:
    """How the builder derives one alternative of a tree rule, or None if it cannot."""
    symbols = alternative.symbols
    if len(symbols) == 1 and isinstance(symbols[0], NonTerminal):
        return _Pass(index[symbols[0].name])
    if not alternative.nonterminals:
        text = "".join(s.text for s in symbols if isinstance(s, Terminal))
        try:
            tree = parse(text, task)
        except DtccError:
            return None
        return _Leaf(text, tree.output) if isinstance(tree, Leaf) else None
    if len(symbols) != 6:
        return None
    lead, test, then_text, then, else_text, other = symbols
    shapes = ((lead, _IF), (then_text, _THEN), (else_text, _ELSE))
    if not all(isinstance(s, Terminal) and p.fullmatch(s.text) for s, p in shapes):
        return None
    if not all(isinstance(s, NonTerminal) for s in (test, then, other)):
        return None
    assert isinstance(lead, Terminal) and isinstance(then_text, Terminal)
    assert isinstance(else_text, Terminal) and isinstance(test, NonTerminal)
    assert isinstance(then, NonTerminal) and isinstance(other, NonTerminal)
    return _If(lead.text, index[test.name], then_text.text, index[then.name], else_text.text,
               index[other.name])
