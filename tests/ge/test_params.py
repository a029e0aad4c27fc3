"""GEParams validation: every bad value is a ConfigError naming its ``ge.<field>`` key."""

from __future__ import annotations

import dataclasses
from typing import Any

import pytest

from dtcc.errors import ConfigError
from dtcc.ge import GEParams


def test_defaults_are_the_thesis_cartpole_oblique_setup() -> None:
    p = GEParams()
    assert (p.n_p, p.genotype_length, p.p_x, p.p_m, p.p_c, p.tournament) == (
        200, 100, 0.0, 1.0, 0.1, 2,
    )
    assert p.codon_max == 40_000 and p.elitism == 0
    assert (p.selection, p.crossover, p.mutation, p.replacement) == (
        "tournament", "one_point", "uniform", "parents",
    )


def test_params_are_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        GEParams().n_p = 3  # type: ignore[misc]


def test_boundary_values_are_accepted() -> None:
    GEParams(n_p=2, genotype_length=1, codon_max=2, p_x=1, p_m=0, p_c=1.0, tournament=2,
             elitism=1, crossover="none", replacement="generational")


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("n_p", 1, "must be >= 2, got 1"),
        ("n_p", 10.0, "must be an integer"),
        ("n_p", True, "must be an integer"),
        ("genotype_length", 0, "must be >= 1"),
        ("codon_max", 1, "must be in [2, "),
        ("codon_max", 2**63, "must be in [2, "),
        ("p_x", 1.5, "probability in [0, 1]"),
        ("p_m", -0.1, "probability in [0, 1]"),
        ("p_c", float("nan"), "probability in [0, 1]"),
        ("p_c", "0.1", "must be a number"),
        ("tournament", 0, "must be in [1, 200]"),
        ("tournament", 201, "must be in [1, 200]"),
        ("elitism", -1, "must be in [0, 199]"),
        ("elitism", 200, "must be in [0, 199]"),
        ("selection", "roulette", "unknown selection 'roulette' (known: tournament)"),
        ("crossover", "two_point", "(known: none, one_point)"),
        ("mutation", "swap", "(known: uniform)"),
        ("replacement", "elitist", "(known: generational, pairs, parents)"),
        ("replacement", None, "unknown replacement None"),
    ],
)
def test_bad_values_name_their_key(field: str, value: Any, message: str) -> None:
    with pytest.raises(ConfigError) as err:
        GEParams(**{field: value})
    assert err.value.where == f"ge.{field}"
    assert message in err.value.what
