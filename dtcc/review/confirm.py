"""Confirm an observation's answer in every deployed form: interpreter, emitted Python, C.

A counterexample is only reported once the code a user would deploy agrees with it: the
emitted module runs in a fresh ``python -I -S`` (standard library only) and the emitted C
is built with gcc's strict C99 flags; observations travel as hex floats, so no decimal
rounding sits between the reviewer's number and the code's. :func:`confirmed` requires the
three answers to be equal (C only where a compiler exists) and refuses the counterexample
otherwise: a reviewer must never be shown an answer the deployed code does not give.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

from dtcc.emit import render
from dtcc.errors import DtccError
from dtcc.ir.execute import act
from dtcc.policy import Policy

__all__ = ["Disagreement", "agreed", "answers", "canonical", "confirmed"]

_PY = """
import runpy, sys
act = runpy.run_path("policy.py")["act"]
answer = act([float.fromhex(v) for v in sys.stdin.read().split()])
if isinstance(answer, tuple):
    print(" ".join(float.hex(v) for v in answer))
elif isinstance(answer, float):
    print(float.hex(answer))
else:
    print(answer)
"""
_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2")


def canonical(answer: int | float | tuple[float, ...]) -> str:
    """An answer as exact text (ints as digits, floats as hex, the sign of zero kept)."""
    if isinstance(answer, tuple):
        return " ".join(float.hex(v) for v in answer)
    return float.hex(answer) if isinstance(answer, float) else str(answer)


def _c_main(kind: str, function: str) -> str:
    if kind == "continuous":
        call = ("double out[POLICY_N_OUTPUTS]; int j; policy_act(obs, out);\n"
                "    for (j = 0; j < POLICY_N_OUTPUTS; j++) printf(j ? \" %a\" : \"%a\", out[j]);\n"
                "    printf(\"\\n\");")
    elif kind == "regression":
        call = f'printf("%a\\n", {function}(obs));'
    else:
        call = f'printf("%d\\n", {function}(obs));'
    return ("#include <stdio.h>\n#include <stdlib.h>\n#include \"policy.h\"\n"
            "int main(void)\n{\n    char token[128];\n    double obs[POLICY_N_INPUTS];\n"
            "    int i;\n    for (i = 0; i < POLICY_N_INPUTS; i++) {\n"
            "        if (scanf(\"%127s\", token) != 1) return 2;\n"
            "        obs[i] = strtod(token, NULL);\n    }\n    {\n    " + call +
            "\n    }\n    return 0;\n}\n")


def _c_answer(policy: Policy, text: str, tmp: Path) -> str | None:
    compiler = shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        return None
    for name, body in render(policy, "c").items():
        (tmp / name).write_text(body, encoding="utf-8")
    function = "policy_predict" if policy.program.task_kind == "tabular" else "policy_act"
    (tmp / "main.c").write_text(_c_main(policy.program.outputs.kind, function), encoding="utf-8")
    build = subprocess.run([compiler, *_FLAGS, "main.c", "policy.c", "-o", "main", "-lm"],
                           cwd=tmp, capture_output=True, text=True, timeout=120)
    if build.returncode != 0:
        raise RuntimeError(f"the emitted C does not build: {build.stderr}")
    done = subprocess.run([str(tmp / "main")], input=text, capture_output=True, text=True,
                          timeout=60, check=True)
    return _normal(done.stdout.strip(), policy.program.outputs.kind)


def _normal(line: str, kind: str) -> str:
    if kind in ("discrete", "classes"):
        return str(int(line))
    values = tuple(float.fromhex(v) for v in line.split())
    return canonical(values if kind == "continuous" else values[0])


def answers(policy: Policy, observation: Sequence[float]) -> dict[str, str | None]:
    """What the interpreter, the emitted Python and the emitted C answer (C: None if no gcc).

    ``policy`` must be resolved (no ``Learned()`` leaf without a recorded action).
    """
    from dtcc.emit import resolve

    text = " ".join(float.hex(float(v)) for v in observation) + "\n"
    kind = policy.program.outputs.kind
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        for file, body in render(policy, "python").items():
            (tmp / file).write_text(body, encoding="utf-8")
        done = subprocess.run([sys.executable, "-I", "-S", "-c", _PY], cwd=tmp, input=text,
                              capture_output=True, text=True, timeout=60, check=True)
        python = _normal(done.stdout.strip(), kind)
        c = _c_answer(policy, text, tmp)
    reference = canonical(act(resolve(policy), [float(v) for v in observation]))
    return {"interpreter": reference, "python": python, "c": c}


class Disagreement(DtccError):
    """The interpreter, the emitted Python and the emitted C answer differently somewhere."""


def agreed(found: Mapping[str, str | None],
           observation: Sequence[float]) -> dict[str, str | None]:
    """``found`` when every answer that ran equals the interpreter's.

    ``None`` stands for a form that could not run (C without a compiler) and is said so.

    Raises:
        Disagreement: two answers differ; the message shows all three.
    """
    reference = found.get("interpreter")
    ran = [value for value in found.values() if value is not None]
    if reference is None or any(value != reference for value in ran):
        shown = ", ".join(f"{form} {value if value is not None else '(not run)'}"
                          for form, value in found.items())
        point = ", ".join(float.hex(float(v)) for v in observation)
        raise Disagreement("verify", f"the deployed forms disagree at ({point}): {shown}; "
                                     "no counterexample is reported (a dtcc bug: please "
                                     "report it with the policy)")
    return dict(found)


def confirmed(policy: Policy, observation: Sequence[float]) -> dict[str, str | None]:
    """:func:`answers`, required to agree (see :func:`agreed`).

    Raises:
        Disagreement: the interpreter, the emitted Python and the emitted C differ.
    """
    return agreed(answers(policy, observation), observation)
