"""The public surface of ``dtcc.ir`` and the parser's robustness on arbitrary text."""

from __future__ import annotations

import subprocess
import sys

from hypothesis import given, settings
from hypothesis import strategies as st

import dtcc.ir
from dtcc.errors import IRError
from dtcc.ir import Leaf, Split, parse

PUBLIC = {
    "parse", "parse_expr", "typecheck", "to_text", "to_json", "from_json", "interpret",
    "evaluate", "expr_to_json", "expr_from_json", "Signature", "Action", "BinOp", "Call",
    "Compare", "Const", "Expr", "Leaf", "Learned", "Neg", "Output", "Slot", "Split", "Tree",
    "Value", "Var",
}


def test_all_is_explicit_and_importable() -> None:
    assert set(dtcc.ir.__all__) == PUBLIC
    for name in dtcc.ir.__all__:
        assert getattr(dtcc.ir, name) is not None


def test_importing_the_printers_first_has_no_cycle() -> None:
    # printers imports dtcc.ir.nodes, whose package imports text, which uses printers.
    for module in ("dtcc.ir.printers", "dtcc.ir.text", "dtcc.ir.typecheck"):
        code = f"import {module}; import dtcc.ir; print(dtcc.ir.to_text(dtcc.ir.parse('leaf')))"
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              check=False)
        assert done.returncode == 0, done.stderr
        assert done.stdout == "leaf\n"


def test_phenotype_text_is_never_evaluated() -> None:
    for text in ("__import__('os').system('false')", "if eval('1') < 2 then leaf else leaf"):
        try:
            parse(text)
        except IRError as err:
            assert err.where[0].isdigit()
        else:
            raise AssertionError("accepted code as a policy")


ALPHABET = st.sampled_from(
    ["if ", "then ", "else ", "leaf", "action(", "slot(", "value(", "lt(", "gt(", "dot([", "x[",
     "]", ")", "(", ",", "0", "1.5", "-", "-0.2", "+", "*", "/", "<", ">=", "!=", " ", "\n",
     "abs(", "min(", "name", "@", "1e999"]
)


@settings(max_examples=300, deadline=None)
@given(st.lists(ALPHABET, max_size=25).map("".join))
def test_arbitrary_text_parses_or_raises_a_located_irerror(text: str) -> None:
    try:
        tree = parse(text)
    except IRError as err:
        line, column = err.where.split(":")
        assert int(line) >= 1 and int(column) >= 1
        assert "\n" not in str(err)
    else:
        assert isinstance(tree, Leaf | Split)
