"""Depth limits: a tree or expression too deep is one clear line at load, never a crash."""

from __future__ import annotations

import json
import math
import random
import subprocess
import sys
from pathlib import Path

import pytest

from dtcc.emit import render
from dtcc.errors import DtccError
from dtcc.ir import from_json, parse, parse_expr, to_json, to_text
from dtcc.ir.limits import MAX_EXPR_DEPTH, MAX_SPLIT_DEPTH, DepthError, expr_depth
from dtcc.ir.nodes import Action, BinOp, Compare, Const, Expr, Leaf, Split, Tree, Var
from dtcc.ir.program import InputSpec, Outputs, Program
from dtcc.policy import Policy
from tests.emit.harness import expected, run_c, run_python

INPUTS = (InputSpec("a", low=-1.0, high=1.0), InputSpec("b", low=-1.0, high=1.0))


def right_nested(depth: int) -> Expr:
    """``1 - (1 - (… - x[0]))``: every level adds a pair of parentheses in every target."""
    expr: Expr = Var(0)
    for i in range(depth - 1):
        expr = BinOp("-" if i % 3 else "/", Const(1.0 + i % 7), expr)
    return expr


def chain(splits: int, expr: Expr) -> Tree:
    """An else chain of ``splits`` tests; the deepest one compares ``expr``."""
    tree: Tree = Split(Compare("<", expr, Const(0.5)), Leaf(splits - 1, Action(1)),
                       Leaf(splits, Action(0)))
    for i in reversed(range(splits - 1)):
        tree = Split(Compare("<", Var(1), Const(-1.0 + i / splits)), Leaf(i, Action(i % 2)),
                     tree)
    return tree


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "dtcc.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120, check=False)


def _one_line(done: subprocess.CompletedProcess[str]) -> str:
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr and done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("dtcc: error: "), done.stderr
    return lines[0]


def _policy_file(tmp_path: Path, name: str, tree_json: str) -> Path:
    doc = Policy(program=Program(INPUTS, Leaf(0, Action(0)), Outputs("discrete", ("l", "r")),
                                 task_id="Toy")).to_json()
    doc.pop("leaves", None)
    doc.pop("metrics", None)
    doc["tree"] = "@TREE@"
    path = tmp_path / name
    path.write_text(json.dumps(doc).replace('"@TREE@"', tree_json), encoding="utf-8")
    return path


def _tree_json(splits: int) -> str:
    text = '{"leaf": N, "output": {"action": 0}}'.replace("N", str(splits))
    for i in reversed(range(splits)):
        text = ('{"if": {"op": "<", "args": [{"var": 0}, {"const": I.0}]}, '
                '"then": {"leaf": I, "output": {"action": 1}}, "else": @}'
                ).replace("I", str(i)).replace("@", text)
    return text


def _expr_json(depth: int) -> str:
    expr = '{"var": 0}'
    for _ in range(depth - 1):
        expr = '{"op": "-", "args": [{"const": 1.0}, ' + expr + "]}"
    return ('{"if": {"op": "<", "args": [' + expr + ', {"const": 0.0}]}, "then": {"leaf": 0, '
            '"output": {"action": 1}}, "else": {"leaf": 1, "output": {"action": 0}}}')


def test_deep_dsl_text_is_one_line_in_the_cli(tmp_path: Path) -> None:
    tree = "if x[0]<1 then leaf else " * 4000 + "leaf"
    assert "200 splits" in _one_line(_cli("inspect", "--expr", tree, cwd=tmp_path))
    expr = "x[0]"
    for _ in range(5000):
        expr = f"1-({expr})"
    line = _one_line(_cli("inspect", "--expr", f"if {expr}<0 then action(1) else action(0)",
                          cwd=tmp_path))
    assert "expression nests 5001 levels deep" in line


@pytest.mark.parametrize(("kind", "depth"), [("tree", 4000), ("tree", 300), ("expr", 5000),
                                           ("expr", 300)])
def test_deep_policy_json_is_one_line_in_every_command(tmp_path: Path, kind: str,
                                                       depth: int) -> None:
    tree = _tree_json(depth) if kind == "tree" else _expr_json(depth)
    name = f"{kind}{depth}"
    path = _policy_file(tmp_path, f"{name}.policy.json", tree)
    for command in (["inspect"], ["compile", "--target", "c"], ["compile", "--target", "python"],
                    ["compile", "--target", "markdown"]):
        line = _one_line(_cli(*command, str(path), cwd=tmp_path))
        assert "deep" in line  # the JSON reader's limit or dtcc's, both say so
    assert not list(tmp_path.glob("policy.*"))


def test_over_the_limit_is_a_depth_error_in_the_api() -> None:
    with pytest.raises(DepthError, match=f"limit is {MAX_EXPR_DEPTH}"):
        parse_expr(to_text(chain(1, right_nested(MAX_EXPR_DEPTH + 1))).split(" < ")[0][3:])
    with pytest.raises(DepthError, match="tree.if.args"):
        from_json(to_json(chain(1, right_nested(MAX_EXPR_DEPTH + 1))))
    deep = chain(MAX_SPLIT_DEPTH + 1, Var(0))
    with pytest.raises(DepthError):
        parse(to_text(deep))
    policy = Policy(program=Program(INPUTS, deep, Outputs("discrete", ("l", "r"))))
    with pytest.raises(DtccError, match="MAX_SPLIT_DEPTH"):
        render(policy, "c")  # built in memory: the emitters check too


def _rows(n: int) -> list[tuple[float, ...]]:
    rng = random.Random(5)
    rows = [(rng.uniform(-2.0, 2.0), rng.uniform(-1.0, 1.0)) for _ in range(n)]
    return [*rows, (math.nan, 0.999), (0.0, 0.999), (math.inf, 0.999), (-0.0, 0.999)]


def test_deepest_allowed_expression_runs_in_python_and_c() -> None:
    expr = right_nested(MAX_EXPR_DEPTH)
    assert expr_depth(expr) == MAX_EXPR_DEPTH
    tree = chain(3, expr)
    assert from_json(to_json(tree)) == tree and parse(to_text(tree)) == tree
    policy = Policy(program=Program(INPUTS, tree, Outputs("discrete", ("l", "r"))))
    rows = _rows(300)
    want = expected(policy, rows)
    assert run_python(policy, rows) == want  # imports: fewer than 200 nested parentheses
    assert run_c(policy, rows) == want


def test_deepest_allowed_tree_compiles_in_c_and_python() -> None:
    tree = chain(MAX_SPLIT_DEPTH, right_nested(MAX_EXPR_DEPTH))
    assert from_json(to_json(tree)) == tree and hash(tree) == hash(parse(to_text(tree)))
    policy = Policy(program=Program(INPUTS, tree, Outputs("discrete", ("l", "r"))))
    rows = _rows(200)
    assert run_c(policy, rows) == expected(policy, rows)
    assert run_python(policy, rows) == expected(policy, rows)  # over helper functions
    assert "leaf" in render(policy, "markdown")["policy.md"]
