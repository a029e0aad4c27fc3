"""Complexity M (thesis eq. 3.4) against hand counts and the values the thesis publishes."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings

from dtcc.ir.nodes import Action, BinOp, Call, Compare, Const, Leaf, Learned, Neg, Split, Tree, Var
from dtcc.ir.parse import parse
from dtcc.metrics import Counts, complexity, counts, depth, inputs_used, leaves, splits, summary
from tests.strategies import trees

# --- values the thesis publishes --------------------------------------------------------------

# CartPole-v1, Table 3.8 "Ours – Orthogonal" 35.60: the text (3.3.1) says the best orthogonal
# tree "has a maximum depth of 2 nodes"; two orthogonal splits (Table 3.1 grammar).
CARTPOLE_ORTHOGONAL = """
if lt(x[3], 0.44) then (if gt(x[2], -0.41) then leaf else leaf) else leaf
"""
# CartPole-v1, Table 3.8 "Ours – Oblique" 24.10: one split lt(<w, x>, c) over the 4 inputs.
CARTPOLE_OBLIQUE = "if lt(dot([0.5, -0.3, 0.9, 0.7]), 0.05) then leaf else leaf"
# MountainCarContinuous-v0, Table 4.4 "Ours – Decision tree" 17.8, described in 4.4.2: "if
# velocity is negative, the agent ... accelerating to the left. Otherwise ... to the right".
MOUNTAINCAR_CONTINUOUS = "if lt(x[1], 0.0) then slot(0) else slot(1)"
# MountainCar-v0, Table 3.9 "Ours – Orthogonal DT" 106.80 (Fig. 3.18): six orthogonal splits.
MOUNTAINCAR_ORTHOGONAL = """
if lt(x[0], -0.9) then (if lt(x[1], 0.0) then leaf else leaf)
else (if gt(x[1], 0.005) then
        (if lt(x[0], 0.25) then leaf else (if lt(x[1], 0.03) then leaf else leaf))
      else (if lt(x[0], -0.4) then leaf else leaf))
"""


def _chain(n: int) -> str:
    """n orthogonal splits nested in the else branch."""
    text = "leaf"
    for i in range(n):
        text = f"if lt(x[{i % 2}], {i / 10}) then leaf else ({text})"
    return text


@pytest.mark.parametrize(
    ("text", "published"),
    [
        (CARTPOLE_ORTHOGONAL, 35.6),  # Table 3.8
        (CARTPOLE_OBLIQUE, 24.1),  # Table 3.8
        (MOUNTAINCAR_CONTINUOUS, 17.8),  # Table 4.4 and Table 4.3 "Best"
        (MOUNTAINCAR_ORTHOGONAL, 106.8),  # Table 3.9
        (_chain(3), 53.4),  # Table 3.8, DDT of [129] simplified (**): 3 splits
        (_chain(6), 106.8),  # Table 3.8, DDT of [129] revised (*): 6 splits
        (_chain(4), 71.2),  # Table 4.3, MountainCarContinuous "Worst": 4 splits
    ],
)
def test_published_values(text: str, published: float) -> None:
    assert complexity(parse(text)) == pytest.approx(published, abs=1e-9)


def test_orthogonal_split_costs_17_8() -> None:
    # Each orthogonal split adds one if, one comparison, a variable, a constant and a leaf.
    for n in range(8):
        assert complexity(parse(_chain(n))) == pytest.approx(17.8 * n, abs=1e-9)


def test_ddt_table_3_8_is_0_2_above_five_splits() -> None:
    # Table 3.8 gives 89.20 for the DDT of [129] (Fig. 3.21); five orthogonal splits give 89.0.
    # The 0.2 is one operand more than our reading sees; the figure is not in the text.
    assert complexity(parse(_chain(5))) == pytest.approx(89.0, abs=1e-9)


LUNAR_WEIGHTS = [  # section 4.4.2, the five splits of the LunarLanderContinuous tree (Fig. 4.4)
    [0.228, 0.336, 0.485, 0.603, -0.421, -0.905, -0.615, -0.704],
    [0.442, -0.175, 0.411, -0.482, -0.578, -0.735, -0.993, 0.390],
    [0.950, -0.493, -0.213, 0.308, -0.661, 0.444, 0.945, 0.199],
    [0.534, -0.406, 0.534, 0.704, -0.024, -0.378, 0.106, -0.759],
    [0.281, 0.571, 0.999, -0.982, 0.214, 0.847, -0.927, 0.301],
]


def _lunar_tree() -> str:
    # Shape from 4.4.2: root, its then-branch holds the 2nd split, whose then holds the 3rd;
    # "the last two conditions ... following the right branch of the third condition".
    w = [f"lt(dot({ws}), 0)" for ws in LUNAR_WEIGHTS]
    fourth = f"if {w[3]} then (if {w[4]} then slot(0) else slot(1)) else slot(2)"
    third = f"if {w[2]} then slot(3) else ({fourth})"
    return f"if {w[0]} then (if {w[1]} then ({third}) else slot(4)) else slot(5)"


def test_lunarlander_continuous_discrepancy() -> None:
    # Table 4.5 publishes 94.7 for this tree. DESIGN's reading (dot expanded: 8 products,
    # 7 sums, the constant 0) gives 156.5. The published number is what one gets when the dot
    # product counts as ONE arithmetic operation on two operands (w, x) and each leaf's
    # 2-component continuous action counts as two operands: chapter 4 counted differently
    # from chapter 3 (CartPole's 24.1 needs the expanded dot, see above).
    tree = parse(_lunar_tree())
    assert splits(tree) == 5 and leaves(tree) == 6
    assert complexity(tree) == pytest.approx(156.5, abs=1e-9)
    chapter4 = Counts(operands=5 * 3 + 6 * 2, operations=5 * 3, non_arithmetic=10, composed=10)
    assert chapter4.m == pytest.approx(94.7, abs=1e-9)


# --- hand counts -----------------------------------------------------------------------------


def test_lone_leaf_is_a_constant() -> None:
    assert complexity(Leaf(0, Action(1))) == 0.0
    assert complexity(parse("leaf")) == 0.0


def test_expression_counts() -> None:
    # x[0] * 2 + -x[1]: operands x0, 2, x1; operations *, +, unary minus (all arithmetic).
    expr = BinOp("+", BinOp("*", Var(0), Const(2.0)), Neg(Var(1)))
    assert counts(expr) == Counts(3, 3, 0, 0)
    assert counts(Const(3.0)).m == 0.0


def test_dot_counts_expanded() -> None:
    test = parse("if dot([1, 2, 3]) < 0 then leaf else leaf").test
    # 3 weights + 3 variables + 0; 3 products, 2 sums, the comparison.
    assert counts(test) == Counts(7, 6, 1, 0)


def test_signed_literal_is_one_operand() -> None:
    assert counts(parse("if x[0] < -0.169 then leaf else leaf").test) == Counts(2, 1, 1, 0)


def test_naoc_counts_composed_calls() -> None:
    # abs(min(x0, 1)) < 2: abs, min, < are non-arithmetic and all composed with each other.
    test = Compare("<", Call("abs", (Call("min", (Var(0), Const(1.0))),)), Const(2.0))
    assert counts(test) == Counts(3, 3, 3, 3)
    # abs(x0 + 1) < 2 inside a split: abs composed (parent <), and so are < and the if.
    tree = Split(Compare("<", Call("abs", (BinOp("+", Var(0), Const(1.0)),)), Const(2.0)),
                 Leaf(0, Action(0)), Leaf(1, Action(1)))
    assert counts(tree) == Counts(5, 4, 3, 3)
    # A lone comparison has no non-arithmetic neighbour: not composed.
    assert counts(Compare("<", BinOp("+", Var(0), Const(1.0)), Const(2.0))) == Counts(3, 2, 1, 0)


def test_counts_of_a_split() -> None:
    # if x0 < 1 then a0 else a1: operands x0, 1, a0, a1; operations <, if; both composed.
    tree = parse("if x[0] < 1 then action(0) else action(1)")
    assert counts(tree) == Counts(4, 2, 2, 2)
    assert complexity(tree) == pytest.approx(-0.2 + 0.2 * 6 + 0.5 * 2 + 3.4 * 2 + 4.5 * 2)


def test_deep_tree_does_not_recurse() -> None:
    # Deeper than dtcc.ir.limits lets text load, so built in memory: M must not recurse.
    tree: Tree = Leaf(400, Learned())
    for i in reversed(range(400)):
        tree = Split(Compare("<", Var(i % 2), Const(i / 10)), Leaf(i, Learned()), tree)
    assert parse(_chain(150)) is not None
    assert complexity(tree) == pytest.approx(17.8 * 400, abs=1e-6)
    assert depth(tree) == 400


def test_summary_and_sizes() -> None:
    tree = parse(MOUNTAINCAR_ORTHOGONAL)
    assert summary(tree) == {"complexity_M": 106.8, "depth": 4, "splits": 6, "leaves": 7,
                             "inputs_used": [0, 1]}
    assert inputs_used(parse("if x[3] < x[1] then leaf else leaf")) == [1, 3]
    assert inputs_used(parse("leaf")) == []


@settings(max_examples=100, deadline=None)
@given(trees(n_inputs=3, max_leaves=8))
def test_m_grows_with_a_split(tree: Split | Leaf) -> None:
    bigger = Split(Compare("<", Var(0), Const(0.0)), tree, Leaf(0, Action(0)))
    assert complexity(bigger) > complexity(tree) >= 0.0


# --- dtcc inspect ----------------------------------------------------------------------------


def _cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    from dtcc.cli import main

    status = main(args)
    out, err = capsys.readouterr()
    return status, out, err


def test_inspect_json(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = _cli(["inspect", "--expr", CARTPOLE_ORTHOGONAL, "--json"], capsys)
    assert status == 0
    assert json.loads(out) == {"complexity_M": 35.6, "depth": 2, "splits": 2, "leaves": 3,
                               "inputs_used": [2, 3]}


def test_inspect_shows_tree_and_table(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = _cli(["inspect", "--expr", "if x[0] < 0.5 then action(0) else action(1)"],
                          capsys)
    assert status == 0
    assert "if x[0] < 0.5" in out and "action(1)" in out
    assert "complexity_M" in out and "17.8" in out


def test_inspect_errors_are_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = _cli(["inspect", "--expr", "if x[0] < then leaf"], capsys)
    assert status == 2 and err.startswith("dtcc: error:") and err.count("\n") == 1
    status, _, err = _cli(["inspect"], capsys)
    assert status == 2 and "POLICY" in err
