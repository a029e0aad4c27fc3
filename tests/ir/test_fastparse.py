"""The fast phenotype reader builds exactly the Lark parser's IR, or declines."""

from __future__ import annotations

import pytest

from dtcc.errors import IRError
from dtcc.ir.fastparse import fast_parse
from dtcc.ir.parse import _run, parse
from dtcc.tasks import get_task

# The random phenotypes of every shipped grammar are compared in tests/test_twins.py (the
# one harness of every fast twin); these are the corner cases.


CORNERS = [
    "if x[0] -0.5 < 1 then leaf else leaf",       # operator position: a subtraction
    "if -0.5 < x[0] then leaf else leaf",         # operand position: one constant
    "if - 0.5 < x[0] then leaf else leaf",        # detached sign: a negation
    "if --0.5 < x[0] then leaf else leaf",        # negation of a signed constant
    "if -x[1] * 2 / 3 + 1 - 4 >= 0 then action(1) else action(0)",
    "if lt(dot([1, -2, 3e-3, .5]), 1.) then (leaf) else if ne(abs(x[0]), min(x[1], max(x[2], "
    "x[3]))) then leaf else leaf",
    "if pole_angle < 0.1 then leaf else leaf",
    "if x[0]<=1e308 then if x[1]==-0.0 then leaf else leaf else leaf",
    "\n if\tx[0]\r\n< 1 then leaf else leaf  \n",
]


@pytest.mark.parametrize("text", CORNERS)
def test_corner_cases_match_lark(text: str) -> None:
    signature = get_task("CartPole-v1").signature
    try:
        want = _run(text, signature, "policy")
    except IRError:
        assert fast_parse(text, signature) is None
        return
    assert fast_parse(text, signature) == want


DECLINED = [
    "if (x[0] < 1) then leaf else leaf",   # ambiguous opening parenthesis: Lark decides
    "if x[0] < 1 then leaf",              # syntax error
    "if y[0] < 1 then leaf else leaf",     # unknown indexed name
    "if x[9] < 1 then leaf else leaf",     # input the task lacks
    "if x[0] < 1e999 then leaf else leaf",  # not a finite double
    "if x[0] < 1 then action(1.5) else leaf",
    "if x[0] < 1 then action(7) else leaf",  # action the task lacks
    "if lt(dot([1, 2]), 1) then leaf else leaf",  # dot needs one weight per input
    "if x[0] < 1 then leaf else leaf é",
    "if iff < 1 then leaf else leaf",
]


@pytest.mark.parametrize("text", DECLINED)
def test_declines_what_it_does_not_accept(text: str) -> None:
    assert fast_parse(text, get_task("CartPole-v1").signature) is None


def test_parse_still_reports_located_errors() -> None:
    with pytest.raises(IRError) as info:
        parse("if x[0] < 1 then leaf", get_task("CartPole-v1").signature)
    assert "end of input" in str(info.value)


def test_parse_takes_the_lark_path_for_parenthesised_conditions() -> None:
    signature = get_task("CartPole-v1").signature
    assert parse("if (x[0] < 1) then leaf else leaf", signature) == parse(
        "if x[0] < 1 then leaf else leaf", signature)


def test_deep_nesting_falls_back_instead_of_overflowing() -> None:
    text = "if x[0] < 1 then " * 150 + "leaf" + " else leaf" * 150
    assert parse(text, None) == _run(text, None, "policy")


@pytest.mark.parametrize("text", ["", "   ", "if", "-", "if x[0] < -", "leaf leaf", "(", "if x[0"])
def test_truncated_text_is_declined_not_an_exception(text: str) -> None:
    assert fast_parse(text, None) is None
