"""PonyGE2-style grammars dtcc has never seen load and map like PonyGE2 reads them."""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.errors import GrammarError
from dtcc.grammar import Terminal, loads

# Written in the style of PonyGE2's supervised-learning and classifier grammars: multi-line
# rules, tabs, quoted terminals holding BNF characters, comments, unit productions and
# GE_RANGE bound from the dataset.
PONYGE = """\
# A PonyGE2-style symbolic-regression / classifier grammar.
<e>  ::=  (<e>+<e>) |
\t \t  (<e>-<e>) |
\t\t  (<e>*<e>) |
\t\t  aq(<e>,<e>) |
\t\t  x[:, <varidx>] |
\t\t  c[<varidx>] # constants, as many as variables
<cf> ::= np.where(<cond>, <cf>, <cf>) | <os>
<cond> ::= (<var> "==" <is>) | <cond> '|' (<var> '<' <is>) | <cond> "#and#" <cond>
<is> ::= GE_RANGE:dataset_n_is
<os> ::= GE_RANGE:dataset_n_os
<var> ::= x.iloc[:, <varidx>]
<varidx> ::= GE_RANGE:dataset_n_vars
"""


def test_ponyge_style_grammar_loads_with_dataset_bindings() -> None:
    grammar = loads(PONYGE, bindings={"dataset_n_vars": 5, "dataset_n_is": 3, "dataset_n_os": 2})
    assert grammar.start == "e"
    assert len(grammar.rules["e"].choices) == 6
    assert len(grammar.rules["varidx"].choices) == 5
    assert [a.text() for a in grammar.rules["cond"].choices] == [
        "(<var> == <is>)", "<cond> | (<var> < <is>)", "<cond> #and# <cond>",
    ]
    unit = [w for w in grammar.warnings if "unit production" in w.what]
    assert [w.where for w in unit] == ["<string>:12:1"]
    unused = [w for w in grammar.warnings if "never used" in w.what]
    assert len(unused) == 5  # <cf> and what only it reaches are not reachable from <e>


def test_ponyge_style_grammar_maps() -> None:
    grammar = loads(PONYGE, bindings={"n_inputs": 5, "dataset_n_is": 3, "n_classes": 2})
    # (<e>+<e>) -> x[:, 3] + c[1]
    mapped = grammar.map([0, 4, 3, 5, 1])
    assert mapped is not None
    assert mapped.phenotype == "(x[:, 3]+c[1])"
    rng = np.random.default_rng(0)
    valid = [grammar.map(g) for g in rng.integers(0, 2**30, size=(300, 200))]
    assert sum(v is not None for v in valid) > 150


def test_unbound_dataset_names_say_what_to_bind() -> None:
    with pytest.raises(GrammarError, match=r"<string>:10:10: GE_RANGE:dataset_n_is needs a value"):
        loads(PONYGE, bindings={"dataset_n_vars": 5})


def test_multi_line_alternatives_drop_indentation_around_breaks() -> None:
    grammar = loads("<code> ::= def f(x):{::}\n    return <v>\n  | pass\n<v> ::= x | 1\n")
    first = grammar.rules["code"].choices[0].symbols[0]
    assert first == Terminal("def f(x):{::}\nreturn ")


def test_rule_head_on_its_own_line_and_rules_without_blank_lines() -> None:
    grammar = loads("<a>\n::= <b><b>\n<b> ::= 0|1\n")
    assert grammar.map([0, 1, 0]) is not None
    assert grammar.map([0, 1, 0]).phenotype == "10"  # type: ignore[union-attr]


# PonyGE2's program-synthesis style: quoted lines concatenated across line breaks, heads
# without spaces (`<progs>::=`), commented-out rules, `{::}` block markers and quoted
# comparison operators.
PROGSYS = """\
<prog> ::= 'a = 0'
           'b = 1'
           <code>
<code> ::= <code><line>'\\n' | <line>'\\n'
<line>::=<var> '=' <expr>
       # a comment between alternatives
       | if <expr> <cmp> <expr>:{:<line>:}
#<line> ::= pass
<cmp> ::= ">=" | "<=" | ">" | "<"
<expr> ::= <var> | <expr> + <var>
<var> ::= a|b
"""


def test_program_synthesis_style_grammar_maps_exactly() -> None:
    grammar = loads(PROGSYS)
    assert list(grammar.rules) == ["prog", "code", "line", "cmp", "expr", "var"]
    assert [a.text() for a in grammar.rules["cmp"].choices] == [">=", "<=", ">", "<"]
    # <prog>, <code> 1 -> <line>\n, <line> 1 -> if ..., <expr> 0 -> <var>, a, <cmp> 3 -> <,
    # <expr> 0, b, <line> 0 -> <var> = <expr>, a, <expr> 0, b
    mapped = grammar.map([0, 1, 1, 0, 0, 3, 0, 1, 0, 0, 0, 1])
    assert mapped is not None
    assert mapped.phenotype == "a = 0\nb = 1\nif a < b:{:a = b:}\n"
