"""The rule sheet: rules in words, raw-unit algebra, escaping, metrics and provenance."""

from __future__ import annotations

import dataclasses
import re

import pytest

from dtcc.emit import render
from dtcc.emit.markdown import md, mermaid_label
from dtcc.emit.prose import number, symbols
from dtcc.ir.nodes import Action, BinOp, Compare, Const, Leaf, Split, Var
from dtcc.ir.program import Features, InputSpec, Outputs, Program
from dtcc.policy import Policy
from tests.emit import policies


def sheet(policy: Policy) -> str:
    return render(policy, "markdown")["policy.md"]


def rules(text: str) -> list[str]:
    return re.findall(r"^\d+\. .*$", text, flags=re.MULTILINE)


def test_orthogonal_rules_read_as_words() -> None:
    found = rules(sheet(policies.cartpole()))
    assert found[0].startswith("1. IF pole angle θ < 0.022 rad AND pole angular velocity ω "
                               "≥ −0.3 rad/s THEN **push right** (leaf 0)")
    assert found[1].startswith("2. IF pole angle θ < 0.022 rad AND pole angular velocity ω "
                               "< −0.3 rad/s THEN **push left**[^nan]")
    assert found[2].startswith("3. IF pole angle θ ≥ 0.022 rad THEN **push right**[^nan]")


def test_coverage_and_visits_when_known() -> None:
    found = rules(sheet(policies.cartpole()))
    assert found[0].endswith("— covers 41.23 % of visited states, 1 234 visits")
    assert found[2].endswith("— 940 visits")
    assert "visits" not in rules(sheet(policies.three_actions()))[0]


def test_nan_footnote_is_defined_once() -> None:
    text = sheet(policies.cartpole())
    assert text.count("[^nan]:") == 1 and "NaN" in text.split("[^nan]:")[1]


def test_not_equal_on_the_else_path_needs_no_footnote() -> None:
    tree = Split(Compare("!=", Var(0), Const(1.0)), Leaf(0, Action(0)), Leaf(1, Action(1)))
    program = Program(inputs=(InputSpec("a", "size s", "cm"),), tree=tree,
                      outputs=Outputs("discrete", ("small", "big")))
    found = rules(sheet(Policy(program=program)))
    assert found == ["1. IF size s ≠ 1 cm THEN **small** (leaf 0)",
                     "2. IF size s = 1 cm THEN **big** (leaf 1)"]
    assert "[^nan]" not in sheet(Policy(program=program))


def test_oblique_is_solved_for_the_dominant_input_in_raw_units() -> None:
    first = rules(sheet(policies.oblique()))[0]
    written, solved = first.split(" ⇔ ")
    assert written == "1. IF 0.1·n(x) − 0.25·n(v) + 0.8·n(θ) + 0.35·n(ω) < 0.41"
    # Independent algebra: sum w_i (u_i - lo_i) / sp_i < 0.41 solved for u_2 (θ).
    w = [0.1, -0.25, 0.8, 0.35]
    lo = [s.low for s in policies.CARTPOLE_INPUTS]
    sp = [s.high - s.low for s in policies.CARTPOLE_INPUTS]
    constant = lo[2] + sp[2] / w[2] * (0.41 + sum(w[i] * lo[i] / sp[i] for i in (0, 1, 3)))
    coef = {i: -sp[2] * w[i] / (w[2] * sp[i]) for i in (0, 1, 3)}

    def term(value: float, symbol: str) -> str:
        return f"{'−' if value < 0 else '+'} {number(abs(value))}·{symbol}"

    want = (f"θ < {number(constant)} {term(coef[0], 'x')} {term(coef[1], 'v')} "
            f"{term(coef[3], 'ω')} (raw units)")
    assert solved.startswith(want), (solved, want)


def test_dominance_is_measured_after_undoing_the_scaling() -> None:
    inputs = (InputSpec("a", "load a", "kg", 0.0, 100.0), InputSpec("b", "rate b", "Hz", 0.0, 1.0))
    test = Compare(">", BinOp("+", BinOp("*", Const(0.9), Var(0)), BinOp("*", Const(0.2), Var(1))),
                   Const(0.5))
    program = Program(inputs=inputs, tree=Split(test, Leaf(0, Action(0)), Leaf(1, Action(1))),
                      outputs=Outputs("discrete", ("stop", "go")), features=Features("minmax"))
    first = rules(sheet(Policy(program=program)))[0]
    assert "⇔ b > 2.5 − 0.045·a (raw units)" in first


def test_single_input_minmax_test_is_shown_in_raw_units() -> None:
    inputs = (InputSpec("a", "load a", "kg", 10.0, 20.0),)
    program = Program(inputs=inputs, tree=Split(Compare("<", Var(0), Const(0.25)),
                                                Leaf(0, Action(0)), Leaf(1, Action(1))),
                      outputs=Outputs("discrete", ("stop", "go")), features=Features("minmax"))
    assert rules(sheet(Policy(program=program)))[0].startswith("1. IF load a < 12.5 kg THEN")


def test_nonlinear_tests_are_shown_as_written() -> None:
    found = rules(sheet(policies.three_actions()))
    assert found[0].startswith("1. IF car velocity v < 1·10⁻⁵ m/s AND p / v ≤ −0.5 THEN")
    assert "max(p, −0) ≠ |v|" in found[2] and "⇔" not in found[2]


def test_lone_leaf_is_always() -> None:
    program = Program(inputs=(InputSpec("a"),), tree=Leaf(0, Action(0)),
                      outputs=Outputs("discrete", ("idle",)))
    assert rules(sheet(Policy(program=program))) == ["1. ALWAYS THEN **idle** (leaf 0)"]


def test_mermaid_flowchart_shape_and_escaping() -> None:
    policy = policies.cartpole()
    outputs = Outputs("discrete", ('say "hi" <now>', "a # & b | c"))
    policy = dataclasses.replace(policy, program=dataclasses.replace(policy.program,
                                                                     outputs=outputs))
    text = sheet(policy)
    chart = text.split("```mermaid\n")[1].split("```")[0]
    assert chart.startswith("flowchart TD\n")
    assert '    n0{"pole angle θ #lt; 0.022 rad"}' in chart
    assert "    n0 -->|yes| n1\n    n0 -->|no| n2" in chart
    assert 'say #quot;hi#quot; #lt;now#gt; (leaf 1)"]' in chart
    assert '"a #35; #amp; b #124; c (leaf 2)"]' in chart
    assert chart.count("-->|yes|") == 2 and chart.count("-->|no|") == 2
    assert "**say \"hi\" \\<now\\>**" in text  # rules escape Markdown, not Mermaid


def test_metrics_table_shows_dashes_for_missing_scores() -> None:
    text = sheet(policies.continuous())
    assert "| test mean ± std | 93.7 ± — |" in text
    assert "| test episodes | — |" in text and "| solved | — |" in text
    assert "| complexity M | 35.6 |" in text and "| splits | 2 |" in text
    full = sheet(policies.cartpole())
    assert "| solved share | 100 % |" in full and "| solved | yes |" in full


def test_title_legend_and_provenance() -> None:
    text = sheet(policies.cartpole())
    assert text.startswith("# Rule sheet: CartPole-v1\n")
    assert "| 2 | `pole_angle` | pole angle θ | θ | rad | −0.418 … 0.418 |" in text
    assert "| grammar | `grammars/cartpole_orthogonal.bnf` |" in text
    assert "| passes | `algebra`, `deadcode`, `merge` |" in text
    assert "| seed | `42` |" in text and "| generation | `17` |" in text
    assert "| command | `dtcc evolve examples/cartpole.toml` |" in text
    assert "| evolved with dtcc | `0.1.0` |" in text
    assert "| generation | — |" in sheet(policies.oblique())


@pytest.mark.parametrize(("value", "text"), [
    (0.022, "0.022"), (-0.3, "−0.3"), (1e-05, "1·10⁻⁵"), (123456.0, "1.235·10⁵"),
    (0.30000000000000004, "0.3"), (-0.0, "−0"),
])
def test_numbers_in_prose(value: float, text: str) -> None:
    assert number(value) == text


def test_symbols_fall_back_to_names_when_shared_or_missing() -> None:
    inputs = (InputSpec("a", "first x"), InputSpec("b", "second x"), InputSpec("c"),
              InputSpec("d", "angle θ"))
    assert symbols(inputs) == ["a", "b", "c", "θ"]


def test_escapers() -> None:
    assert md("a_b *c* | <d> &amp;") == "a\\_b \\*c\\* \\| \\<d\\> \\&amp;"
    assert mermaid_label('x < "y"') == "x #lt; #quot;y#quot;"


def test_hostile_text_stays_literal() -> None:
    text = sheet(policies.hostile())
    assert "| command | ``dtcc `evolve` \\| x`` |" in text
    assert "**θ \\<b\\>\\&amp; \\| x**" in text
    assert "1. IF speed > load THEN" in text  # no symbol taken from "`x`", no ⇔ repeat
    for line in text.splitlines():
        if line.startswith("| "):
            assert len(re.findall(r"(?<!\\)\|", line)) == line.count(" | ") + 2, line


def test_every_negative_number_on_the_sheet_has_the_true_minus() -> None:
    """Issue 10, item 19: the inputs table printed -4.8 where the rules print −0.018."""
    import re
    from pathlib import Path

    from dtcc.emit import render
    from dtcc.policy import load

    policy = load(Path(__file__).resolve().parents[1] / "data" / "quick_cartpole.policy.json")
    sheet = render(policy, "markdown", "policy")["policy.md"]
    assert "−4.8 … 4.8" in sheet and "−0.018" in sheet
    assert re.search(r"(?<![\w.])-\d", sheet) is None


@pytest.mark.parametrize("op", ["<", "<=", ">", ">=", "==", "!="])
def test_one_input_tests_read_as_sympy_solves_them(op: str,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """The sympy-free path for ``x op c`` gives the words the exact algebra gives."""
    import random

    from dtcc.emit import prose

    rng = random.Random(op)
    values = [0.0, -0.0, 1e-299, -2.5e-300, 1e300, -1e308, 0.1, -3.0] + [
        rng.uniform(-1, 1) * 10.0 ** rng.randint(-12, 12) for _ in range(40)]
    program = policies.cartpole().program
    tests = [Compare(op, Var(i % 4), Const(v)) for i, v in enumerate(values)]
    fast = [prose.describe(t, program, md) for t in tests]
    monkeypatch.setattr(prose, "_one_input", lambda test, program: None)
    assert fast == [prose.describe(t, program, md) for t in tests]
