"""An independent oracle for Algorithm 2: rewrite a list of symbols, leftmost first.

It reads the loader's model (``Choices[k]``), never the compiled tables, so agreement
checks the compiler as well as the walk.
"""

from __future__ import annotations

from collections.abc import Sequence

from dtcc.grammar import Grammar, NonTerminal, Symbol, Terminal


def reference_map(
    grammar: Grammar, genotype: Sequence[int], max_wraps: int = 0, consume_unit: bool = True
) -> tuple[str, int, int] | None:
    sentence: list[Symbol] = [NonTerminal(grammar.start)]
    i = used = wraps = 0
    while True:
        first = next((j for j, s in enumerate(sentence) if isinstance(s, NonTerminal)), None)
        if first is None:
            return "".join(s.text for s in sentence if isinstance(s, Terminal)), used, wraps
        symbol = sentence[first]
        assert isinstance(symbol, NonTerminal)
        choices = grammar.rules[symbol.name].choices
        if len(choices) == 1 and not consume_unit:
            k = 0
        else:
            if i == len(genotype):
                if wraps >= max_wraps or not genotype:
                    return None
                wraps, i = wraps + 1, 0
            k = genotype[i] % len(choices)
            i, used = i + 1, used + 1
        sentence[first : first + 1] = list(choices[k].symbols)
