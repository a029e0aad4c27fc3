"""The shared value checks: the message names the bound actually broken."""

import math

import pytest

from dtcc.errors import ConfigError
from dtcc.validate import check_choice, check_int, check_number, check_probability


@pytest.mark.parametrize(("args", "message"), [
    (("k", 10**21, 0), "must be in [0, 4611686018427387904], got an integer of 22 digits"),
    (("k", -1, 0), "must be >= 0, got -1"),
    (("k", 11, 0, 10), "must be in [0, 10], got 11"),
    (("k", True, 0), "must be an integer, got True"),
    (("k", 10**50_000, 0), "got an integer of about 50001 digits"),
])
def test_check_int(args: tuple[object, ...], message: str) -> None:
    with pytest.raises(ConfigError) as info:
        check_int(*args)  # type: ignore[arg-type]
    assert message in str(info.value)


def test_numbers_probabilities_and_choices() -> None:
    assert check_int("k", 5, 0) == 5 and check_number("k", 2, 0.0) == 2.0
    for bad in (math.nan, math.inf, 10**400, "1"):
        with pytest.raises(ConfigError):
            check_number("k", bad)
    for bad in (-0.1, 1.5, math.nan):
        with pytest.raises(ConfigError, match="probability"):
            check_probability("k", bad)
    with pytest.raises(ConfigError, match="one of a, b"):
        check_choice("k", "c", {"a", "b"})
