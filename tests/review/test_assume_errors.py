"""``--assume`` parse errors quote what the user typed (issue 25, item 19).

The condition is parsed inside a one-split tree; the errors once showed that wrapping
(``near "if theta > ^then action(0) else acti…"``, a column counted in it, a ``then`` the
user never wrote). Now the line quotes the text given, counts its column in that text and
puts the ``^`` in it; a condition that ends too early says it found the end. Through the
real CLI: one line, exit status 2 like every other bad option.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from dtcc.cli import main

CARTPOLE = Path(__file__).parents[1] / "data" / "quick_cartpole.policy.json"

CASES = [
    ("theta >", 'column 8: expected an expression, found the end near "theta >^"'),
    ("theta + > 1", "column 9: expected an expression, found '>' near \"theta + ^> 1\""),
    ("(theta > 1", "column 11: expected ')', found the end near \"(theta > 1^\""),
    ("foo > 1", "column 1: unknown variable 'foo'"),
    ("theta", "or an arithmetic operator, found the end near \"theta^\""),
    ("theta > 0.1 and", "expected the end or an arithmetic operator, found 'and' near "
                        "\"theta > 0.1 ^and\""),
    ("", 'column 1: expected a condition, found the end near "^"'),
    ("theta > 1 then", "write one condition, e.g. 'theta > 0.1', without if/then/else"),
    ("theta > 1 then action(0) else if theta < 0", "without if/then/else"),
]


@pytest.mark.parametrize(("text", "told"), CASES, ids=[repr(t) for t, _ in CASES])
def test_an_assume_error_quotes_the_text_given(text: str, told: str,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["verify", str(CARTPOLE), "--assume", text, "--expect",
                   "action == push_right"])
    err = capsys.readouterr().err.strip()
    assert status == 2
    assert "\n" not in err and err.startswith(f"dtcc: error: --assume: {text!r}: "), err
    assert told in err, err
    for wrapping in ("action(0)", "action(1)", "if "):
        assert wrapping not in err.removeprefix(f"dtcc: error: --assume: {text!r}"), err


def test_a_good_assumption_still_reads_as_before(capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["verify", str(CARTPOLE), "--assume", "theta > 0.1", "--assume",
                   "omega > -0.3", "--expect", "action == push_right"])
    assert status == 0, capsys.readouterr().err
