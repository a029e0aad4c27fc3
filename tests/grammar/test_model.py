"""The model's lazy pieces: decimal printing and the choice list over grids."""

from __future__ import annotations

from decimal import Decimal

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.grammar import Choices, Grid, Listed, loads
from dtcc.grammar.model import format_decimal


@pytest.mark.parametrize(
    ("value", "text"),
    [
        ("-3.30", "-3.3"), ("0.0010", "0.001"), ("0E-5", "0"), ("-0.0", "0"), ("1E+1", "10"),
        ("100", "100"), ("-0.169", "-0.169"), ("2.5000", "2.5"),
    ],
)
def test_format_decimal_is_the_shortest_plain_decimal(value: str, text: str) -> None:
    assert format_decimal(Decimal(value)) == text


@settings(max_examples=150, deadline=None)
@given(
    start=st.decimals(min_value=-100, max_value=100, places=3),
    step=st.decimals(min_value=Decimal("0.001"), max_value=10, places=3),
    k=st.integers(0, 5000),
)
def test_grid_points_are_exact_and_read_back(start: Decimal, step: Decimal, k: int) -> None:
    grid = Grid(start, step, k + 1)
    text = grid.text(k)
    assert Decimal(text) == start + k * step
    assert "E" not in text and (text == "0" or not text.rstrip("0").endswith("."))
    assert float(text) == pytest.approx(float(start) + k * float(step), abs=1e-9)


def test_choices_index_across_segments() -> None:
    choices = loads("<a> ::= p | GE_RANGE:3 | q\n").rules["a"].choices
    assert isinstance(choices, Choices)
    assert [type(s) for s in choices.segments] == [Listed, Grid, Listed]
    assert [a.text() for a in choices] == ["p", "0", "1", "2", "q"]
    assert choices[-1].text() == "q"
    assert [a.text() for a in choices[1:4]] == ["0", "1", "2"]
    with pytest.raises(IndexError):
        choices[5]


def test_grid_value_rejects_out_of_range() -> None:
    with pytest.raises(IndexError):
        Grid(Decimal(0), Decimal(1), 3).value(3)
