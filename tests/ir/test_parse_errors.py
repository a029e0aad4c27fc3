"""Parser errors: one line, ``line:column``, what was expected and found, a caret snippet."""

from __future__ import annotations

import pytest

from dtcc.errors import IRError
from dtcc.ir import Signature, parse

TREE = "a tree (if, leaf, action(k), slot(k) or value(v))"
ARITH = "an arithmetic operator"
COMP = "a comparison (< <= > >= == !=)"

CASES = [
    ("if x[0] <  then leaf else leaf",
     '1:12: expected an expression, found \'then\' near "if x[0] <  ^then leaf else leaf"'),
    ("",
     f'1:1: expected {TREE}, found end of input near "^"'),
    ("leaf leaf",
     '1:6: expected end of input, found \'leaf\' near "leaf ^leaf"'),
    ("if x[0] < 1 then leaf",
     '1:22: expected \'else\', found end of input near "if x[0] < 1 then leaf^"'),
    ("if x[0] then leaf else leaf",
     f'1:9: expected {COMP} or {ARITH}, found \'then\' near "if x[0] ^then leaf else leaf"'),
    ("if then leaf else leaf",
     '1:4: expected a condition, found \'then\' near "if ^then leaf else leaf"'),
    ("action(-1)",
     '1:8: expected an integer >= 0, found \'-1\' near "action(^-1)"'),
    ("action(1.5)",
     '1:8: expected an integer >= 0, found \'1.5\' near "action(^1.5)"'),
    ("if x[0] < 1 @ then leaf else leaf",
     f'1:13: expected \'then\' or {ARITH}, found \'@\' near "if x[0] < 1 ^@ then leaf else leaf"'),
    ("if x[0] < 0.5\n then leaf\n else lef",
     f'3:7: expected {TREE}, found \'lef\' near "… < 0.5  then leaf  else ^lef"'),
    ("if x[0] < 1 then leaf else iff",
     f'1:28: expected {TREE}, found \'iff\' near "…x[0] < 1 then leaf else ^iff"'),
    ("if lt(x[0] 1) then leaf else leaf",
     f'1:12: expected \',\' or {ARITH}, found \'1\' near "if lt(x[0] ^1) then leaf else leaf"'),
    ("if x[0 < 1 then leaf else leaf",
     '1:8: expected \']\', found \'<\' near "if x[0 ^< 1 then leaf else leaf"'),
    ("if dot([]) < 1 then leaf else leaf",
     '1:9: expected an expression, found \']\' near "if dot([^]) < 1 then leaf else le…"'),
    ("if x[0] < 1 then leaf else leaf)",
     '1:32: expected end of input, found \')\' near "… < 1 then leaf else leaf^)"'),
    ("if y[0] < 1 then leaf else leaf",
     "1:4: unknown indexed variable 'y' (write inputs as x[i]) "
     'near "if ^y[0] < 1 then leaf else …"'),
    ("value(1e999)",
     '1:7: number \'1e999\' is too large for a double near "value(^1e999)"'),
    ("if abs(x[0], 1) < 1 then leaf else leaf",
     f'1:12: expected \')\' or {ARITH}, found \',\' near "if abs(x[0]^, 1) < 1 then leaf else …"'),
]


@pytest.mark.parametrize(("text", "message"), CASES)
def test_error_message_is_exact(text: str, message: str) -> None:
    with pytest.raises(IRError) as err:
        parse(text)
    assert str(err.value) == message
    assert "\n" not in str(err.value)


def test_location_is_separate_from_message() -> None:
    with pytest.raises(IRError) as err:
        parse("if x[0] < 1\nthen leaf\nelse\n  leaf leaf")
    assert err.value.where == "4:8"
    assert err.value.what.startswith("expected end of input, found 'leaf' near ")


def test_task_errors_point_at_the_offending_token() -> None:
    task = Signature(("speed", "angle"), "discrete", 2)
    with pytest.raises(IRError) as err:
        parse("if speed < 1 then leaf else if x[5] > 0 then action(1) else leaf", task)
    assert str(err.value) == (
        '1:34: x[5] is out of range (the task has 2 inputs) near '
        '"…< 1 then leaf else if x[^5] > 0 then action(1) el…"'
    )
    with pytest.raises(IRError) as err:
        parse("if speed < spin then leaf else leaf", task)
    assert str(err.value) == (
        "1:12: unknown variable 'spin' (the task's inputs: speed, angle) near "
        '"if speed < ^spin then leaf else leaf"'
    )


def test_long_input_list_is_abbreviated() -> None:
    task = Signature(tuple(f"v{i}" for i in range(10)), "discrete", 2)
    with pytest.raises(IRError, match=r"inputs: v0, v1, v2, v3, v4, v5, v6, v7, …\)"):
        parse("if w < 1 then leaf else leaf", task)
