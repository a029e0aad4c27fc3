"""Every tree the IR accepts compiles (issue 25, item 20): 200 splits deep in Python and C.

The IR loads trees up to ``MAX_SPLIT_DEPTH`` splits deep; CPython refuses more than 100
indentation levels, so the Python target lays a deep tree out over helper functions. The
emitted module and the C file must answer exactly as the interpreter on every path, and
``verify`` must confirm a counterexample on such a policy in every deployed form.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dtcc.emit import render, resolve
from dtcc.ir.execute import act
from dtcc.ir.jsonio import from_json, to_json
from dtcc.ir.limits import MAX_SPLIT_DEPTH
from dtcc.ir.nodes import Action, Compare, Const, Leaf, Split, Tree, Var
from dtcc.ir.program import Outputs, Program
from dtcc.ir.walk import depth, leaves, number_leaves
from dtcc.policy import LeafStats, Policy
from dtcc.review import verify
from dtcc.tasks import get_task


def _deep(levels: int) -> Tree:
    """A path ``levels`` splits deep that turns between then- and else-branches.

    Runs of ``then`` nest blocks (the indentation grows), runs of ``else`` are ``elif``
    chains: both layouts reach the full depth, built from the bottom up without recursion.
    """
    node: Tree = Leaf(0, Action(2))
    for i in reversed(range(levels)):
        test = Compare("<", Var(i % 2), Const(round(0.5 - i * 0.004, 6) if i % 2 == 0
                                               else round(0.07 - i * 0.0003, 6)))
        off = Leaf(0, Action(i % 3))
        node = Split(test, node, off) if (i // 7) % 2 == 0 else Split(
            Compare(">=", test.left, test.right), off, node)
    return number_leaves(node)


def _policy(tree: Tree) -> Policy:
    task = get_task("MountainCar-v0")
    program = Program(task.inputs, tree, Outputs("discrete", task.actions), task_id=task.id)
    return Policy(program, {leaf.id: LeafStats(action=leaf.output.k)  # type: ignore[union-attr]
                            for leaf in leaves(tree)})


def _observations(policy: Policy) -> list[tuple[float, float]]:
    """Points that reach every leaf: each threshold and its neighbours, plus random ones."""
    rng = np.random.default_rng(3)
    xs = [0.5 - i * 0.004 for i in range(0, MAX_SPLIT_DEPTH, 2)]
    vs = [0.07 - i * 0.0003 for i in range(1, MAX_SPLIT_DEPTH, 2)]
    pts = [(x + dx, v + dv) for x, v in zip(xs, vs, strict=False)
           for dx in (-1e-4, 0.0, 1e-4) for dv in (-1e-5, 0.0, 1e-5)]
    pts += [(float(rng.uniform(-1.2, 0.6)), float(rng.uniform(-0.07, 0.07)))
            for _ in range(300)]
    return pts


def test_the_ir_accepts_the_deepest_tree_and_both_targets_render_it() -> None:
    tree = _deep(MAX_SPLIT_DEPTH)
    assert depth(tree) == MAX_SPLIT_DEPTH
    policy = _policy(from_json(to_json(tree)))
    files = render(policy, "python")
    assert set(files) == {"policy.py"}
    assert render(policy, "c")


def test_deep_python_answers_as_the_interpreter(tmp_path: Path) -> None:
    policy = _policy(_deep(MAX_SPLIT_DEPTH))
    for name, body in render(policy, "python").items():
        (tmp_path / name).write_text(body, encoding="utf-8")
    points = _observations(policy)
    script = ("import runpy, sys\nact = runpy.run_path('policy.py')['act']\n"
              "for line in sys.stdin:\n    print(act([float.fromhex(v) for v in line.split()]))\n")
    done = subprocess.run([sys.executable, "-I", "-S", "-c", script], cwd=tmp_path,
                          input="".join(f"{float.hex(a)} {float.hex(b)}\n" for a, b in points),
                          capture_output=True, text=True, timeout=120, check=True)
    program = resolve(policy)
    want = [str(act(program, p)) for p in points]
    assert done.stdout.split() == want
    assert len(set(want)) == 3  # every action is reached, so deep leaves were run


@pytest.mark.c_lang
def test_deep_tree_verify_confirms_in_python_and_c() -> None:
    policy = _policy(_deep(MAX_SPLIT_DEPTH))
    result = verify(policy, [], "action == left", search=200)
    assert result.verdict == "fails" and result.confirmed is not None
    assert result.confirmed["python"] == result.confirmed["interpreter"]
    assert result.confirmed["c"] == result.confirmed["interpreter"]


def test_shallow_trees_keep_one_function() -> None:
    text = render(_policy(_deep(95)), "python")["policy.py"]
    assert "_subtree" not in text
