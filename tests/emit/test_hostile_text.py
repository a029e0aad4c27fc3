"""Issue 10 item 12b: inputs that crashed or mis-compiled a target, each run for real."""

from __future__ import annotations

import math
import random
import subprocess
import tempfile
from pathlib import Path

import pytest

from dtcc.emit import render
from dtcc.errors import DtccError
from dtcc.ir import parse
from dtcc.ir.nodes import Action, Compare, Leaf, Split, Var
from dtcc.ir.program import InputSpec, Outputs, Program, Signature
from dtcc.policy import Policy
from tests.emit.harness import expected, run_c, run_python

ROWS = [(-1.0, 0.5), (0.0, 0.0), (0.25, -0.5), (math.nan, 1.0), (math.inf, -math.inf),
        *((random.Random(k).uniform(-2, 2), random.Random(-k).uniform(-2, 2)) for k in range(60))]


def _policy(inputs: tuple[InputSpec, ...], names: tuple[str, ...] = ("stop", "go"),
            text: str = "if a < b then action(1) else action(0)", task_id: str = "Toy-v0",
            metrics: dict[str, object] | None = None) -> Policy:
    tree = parse(text, Signature(tuple(s.name for s in inputs), "discrete", len(names)))
    program = Program(inputs=inputs, tree=tree, outputs=Outputs("discrete", names),
                      task_id=task_id)
    return Policy(program=program, metrics=dict(metrics or {}))


def _all_targets_agree(policy: Policy) -> dict[str, str]:
    files: dict[str, str] = {}
    for target in ("python", "c", "markdown"):
        for name, text in render(policy, target).items():
            text.encode("utf-8")  # writable as UTF-8
            files[name] = text
    want = expected(policy, ROWS)
    assert run_python(policy, ROWS) == want
    assert run_c(policy, ROWS) == want
    return files


INPUTS = (InputSpec("a", "speed a", "m", -2.0, 2.0), InputSpec("b", "load b", "kg", -2.0, 2.0))


def test_max_with_a_division_by_zero_renders_in_words() -> None:
    policy = _policy(INPUTS, text="if max(a, 1 / 0) < 0 then action(1) else action(0)")
    sheet = _all_targets_agree(policy)["policy.md"]
    assert "max(speed a, 1 / 0) < 0" in sheet or "max(a, 1 / 0) < 0" in sheet


def test_lone_surrogates_are_escaped_everywhere() -> None:
    inputs = (InputSpec("a", "speed \ud800", "m\udfff", -2.0, 2.0), INPUTS[1])
    policy = _policy(inputs, names=("stop\ud800", "go"), task_id="Toy\ud800-v0",
                     metrics={"note": "x\ud800"})
    files = _all_targets_agree(policy)
    assert "\\\\ud800" in files["policy.md"]  # Markdown shows the backslash literally
    assert "\\\\ud800" in files["policy.c"]  # the C string holds the six characters


def test_control_characters_are_escaped_in_c_and_markdown() -> None:
    policy = _policy(INPUTS, names=("st\x00op", "g\x1bo"))
    files = _all_targets_agree(policy)
    assert "\x00" not in "".join(files.values()) and "\x1b" not in "".join(files.values())
    assert '"st\\\\x00op"' in files["policy.c"]
    assert "st\\\\x00op" in files["policy.md"]


def test_question_marks_never_form_a_trigraph() -> None:
    policy = _policy(INPUTS, metrics={"note": "???/ ??= ??"}, task_id="T???/")
    files = _all_targets_agree(policy)
    assert "??" not in files["policy.c"] and "??" not in files["policy.h"]
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in files.items():
            (Path(tmp) / name).write_text(text, encoding="utf-8")
        for flags in (["-std=c99", "-trigraphs", "-Werror=trigraphs", "-Wall", "-Werror"], []):
            done = subprocess.run(["gcc", *flags, "-c", "policy.c", "-o", "policy.o"], cwd=tmp,
                                  capture_output=True, text=True, timeout=60, check=False)
            assert done.returncode == 0, done.stderr


@pytest.mark.parametrize("name", ["M_PI", "M_E", "M_SQRT2", "M_PIl"])
def test_math_macro_names_are_refused_by_c_and_fine_in_python(name: str) -> None:
    inputs = (InputSpec(name, "angle", "rad", -2.0, 2.0), INPUTS[1])
    tree = Split(Compare("<", Var(0), Var(1)), Leaf(0, Action(1)), Leaf(1, Action(0)))
    policy = Policy(program=Program(inputs, tree, Outputs("discrete", ("stop", "go"))))
    with pytest.raises(DtccError, match=f"'{name}' is a keyword or reserved name in generated C"):
        render(policy, "c")
    assert run_python(policy, ROWS) == expected(policy, ROWS)


def test_plain_gcc_builds_math_using_code() -> None:
    # gnu17 (gcc's default) defines M_PI & co. in <math.h>; abs() pulls that header in.
    policy = _policy(INPUTS, text="if abs(a) < b then action(1) else action(0)")
    files = _all_targets_agree(policy)
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in files.items():
            (Path(tmp) / name).write_text(text, encoding="utf-8")
        done = subprocess.run(["gcc", "-c", "policy.c", "-o", "policy.o"], cwd=tmp,
                              capture_output=True, text=True, timeout=60, check=False)
        assert done.returncode == 0, done.stderr


def test_huge_minmax_bounds_are_refused_alike_by_reference_and_emitters() -> None:
    from dtcc.ir.execute import act
    from dtcc.ir.program import Features

    inputs = (InputSpec("a", low=-1e308, high=1e308), INPUTS[1])
    program = Program(inputs, parse("if x[0] < x[1] then action(1) else action(0)"),
                      Outputs("discrete", ("stop", "go")), Features("minmax"))
    with pytest.raises(DtccError, match="finite span") as reference:
        act(program, (0.0, 0.0))
    for target in ("python", "c", "markdown"):
        with pytest.raises(DtccError) as emitted:
            render(Policy(program=program), target)
        assert str(emitted.value) == str(reference.value)
    assert "constant must be finite" not in str(reference.value)
