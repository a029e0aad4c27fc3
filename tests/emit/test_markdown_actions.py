"""The rule sheet of a continuous policy: the action table, its units and which leaf uses it."""

from __future__ import annotations

import re

from dtcc.emit import render
from dtcc.ir.nodes import Action, Compare, Const, Leaf, Learned, Slot, Split, Var
from dtcc.ir.program import InputSpec, Outputs, Program
from dtcc.policy import LeafStats, Policy
from tests.emit import policies

INPUTS = (InputSpec("height", "height h", "m", 0.0, 10.0),
          InputSpec("speed", "speed s", "m/s", -5.0, 5.0))
TABLE = ((0.4123456, -0.7654321), (-1.0, 1e-05), (0.25, 123456.0), (0.0, -0.0))


def lander(leaves: dict[int, LeafStats] | None = None) -> Policy:
    """Three leaves over a four-slot, two-component table: slot 0 twice, slots 1 and 3 unused."""
    tree = Split(Compare("<", Var(0), Const(2.0)), Leaf(0, Slot(0)),
                 Split(Compare(">", Var(1), Const(0.5)), Leaf(1, Slot(2)), Leaf(2, Learned())))
    outputs = Outputs("continuous", ("main_engine", "lateral engine"), TABLE, ("N", ""))
    stats = {2: LeafStats(action=0)} if leaves is None else leaves
    return Policy(program=Program(inputs=INPUTS, tree=tree, outputs=outputs, task_id="lander"),
                  leaves=stats)


def sheet(policy: Policy) -> str:
    return render(policy, "markdown")["policy.md"]


def section(text: str, title: str) -> str:
    """The body of ``## title`` up to the next heading."""
    match = re.search(rf"^## {title}\n(.*?)(?=^## )", text, flags=re.MULTILINE | re.DOTALL)
    assert match is not None, f"no {title} section"
    return match.group(1)


def table(text: str) -> list[list[str]]:
    """The cells of the Actions table, header first, separator dropped."""
    lines = [line for line in section(text, "Actions").splitlines() if line.startswith("|")]
    assert set(lines[1]) == {"|", "-"}
    return [[cell.strip() for cell in line.strip("|").split(" | ")]
            for i, line in enumerate(lines) if i != 1]


def test_every_slot_is_listed_with_its_numbers_units_and_leaves() -> None:
    stats = {0: LeafStats(coverage=0.25), 1: LeafStats(coverage=0.125),
             2: LeafStats(action=0, coverage=0.5)}
    assert table(sheet(lander(stats))) == [
        ["slot", "main engine [N]", "lateral engine", "used by leaves", "coverage"],
        ["0", "0.4123", "−0.7654", "0, 2", "75 %"],
        ["1", "−1", "1·10⁻⁵", "—", "—"],
        ["2", "0.25", "1.235·10⁵", "1", "12.5 %"],
        ["3", "0", "−0", "—", "—"],
    ]


def test_coverage_is_a_dash_when_unknown_and_a_bound_when_partly_known() -> None:
    rows = table(sheet(lander()))[1:]
    assert [row[-1] for row in rows] == ["—"] * 4
    partial = {0: LeafStats(coverage=0.25), 2: LeafStats(action=0)}
    assert table(sheet(lander(partial)))[1][-1] == "≥ 25 %"


def test_actions_section_sits_between_inputs_and_rules() -> None:
    text = sheet(lander())
    assert text.index("## Inputs") < text.index("## Actions") < text.index("## Rules")
    assert "the code uses the exact doubles" in section(text, "Actions")


def test_rules_name_components_with_units_and_the_slot() -> None:
    text = sheet(lander())
    rules = re.findall(r"^\d+\. .*$", text, flags=re.MULTILINE)
    assert rules[0].endswith("THEN **main engine = 0.4123 N, lateral engine = −0.7654** "
                             "(slot 0) (leaf 0)")
    assert rules[1].endswith("THEN **main engine = 0.25 N, lateral engine = 1.235·10⁵**"
                             "[^nan] (slot 2) (leaf 1)")
    assert "(slot 0) (leaf 2)" in rules[2] and "output (" not in text
    assert '["main engine = 0.4123 N, lateral engine = −0.7654 (slot 0) (leaf 0)"]' in text


def test_unnamed_components_fall_back_to_output_i() -> None:
    text = sheet(policies.continuous())
    assert table(text)[0] == ["slot", "output 0 [N]", "output 1", "used by leaves", "coverage"]
    assert "THEN **output 0 = 1 N, output 1 = 0.5** (slot 1) (leaf 0)" in text


def test_units_and_names_are_escaped() -> None:
    tree = Split(Compare("<", Var(0), Const(1.0)), Leaf(0, Slot(0)), Leaf(1, Slot(0)))
    outputs = Outputs("continuous", ("a|b",), ((2.0,),), ("^nan",))
    text = sheet(Policy(program=Program(inputs=INPUTS, tree=tree, outputs=outputs)))
    assert table(text)[0][1] == "a\\|b [\\^nan]"
    assert table(text)[1] == ["0", "2", "0, 1", "—"]


def test_discrete_and_other_sheets_have_no_actions_section() -> None:
    for make in (policies.cartpole, policies.three_actions, policies.regression,
                 policies.literals):
        text = sheet(make())
        assert "## Actions" not in text and "(slot" not in text
    tree = Split(Compare("<", Var(0), Const(1.0)), Leaf(0, Action(0)), Leaf(1, Action(1)))
    discrete = Program(inputs=INPUTS, tree=tree, outputs=Outputs("discrete", ("up", "down")))
    assert "## Actions" not in sheet(Policy(program=discrete))
