"""Run emitted artefacts for real and compare them with ``dtcc.ir.execute.act``.

One subprocess (Python) or one gcc build (C) per tree; all observations go through stdin
in one go as hex floats, so no decimal rounding sneaks in between the test and the code.
"""

from __future__ import annotations

import math
import random
import subprocess
import sys
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path

from dtcc.emit import render, resolve
from dtcc.ir.execute import act
from dtcc.ir.nodes import BinOp, Call, Compare, Const, Expr, Neg, Var
from dtcc.ir.program import Program
from dtcc.ir.walk import splits
from dtcc.policy import Policy

SPECIALS = (0.0, -0.0, math.nan, math.inf, -math.inf, 1e-300, -1e-300, 5e-324)
GCC_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")
SANITIZE = ("-fsanitize=undefined,address", "-fno-sanitize-recover=all", "-g", "-O1")

Answer = int | float | tuple[float, ...]


def _constants(expr: Expr) -> Iterable[float]:
    stack = [expr]
    while stack:
        node = stack.pop()
        match node:
            case Const(value=value):
                yield value
            case Var():
                pass
            case Neg(operand=operand):
                stack.append(operand)
            case BinOp(left=left, right=right):
                stack.extend((left, right))
            case Call(args=args):
                stack.extend(args)
            case _:
                raise TypeError(type(node).__name__)


def _near(value: float, steps: int = 2) -> list[float]:
    found = [value]
    up = down = value
    for _ in range(steps):
        up, down = math.nextafter(up, math.inf), math.nextafter(down, -math.inf)
        found += [up, down]
    return found


def _pool(program: Program, i: int) -> list[float]:
    """Values of input ``i`` worth trying: thresholds ±ulps, bounds, specials."""
    spec = program.inputs[i]
    thresholds: set[float] = set()
    test: Compare
    for split in splits(program.tree):
        test = split.test
        thresholds.update(_constants(test.left))
        thresholds.update(_constants(test.right))
    if program.features.kind == "minmax":
        span = spec.high - spec.low
        thresholds = {spec.low + t * span for t in thresholds}
    pool = [*SPECIALS]
    for value in [*thresholds, spec.low, spec.high]:
        if math.isfinite(value):
            pool += _near(value)
    return pool


def observations(program: Program, n: int = 10_000, seed: int = 0) -> list[tuple[float, ...]]:
    """``n`` observations: random within bounds, pool values, and mixtures of both."""
    rng = random.Random(seed)
    pools = [_pool(program, i) for i in range(len(program.inputs))]

    def uniform(i: int) -> float:
        spec = program.inputs[i]
        low = spec.low if math.isfinite(spec.low) else -10.0
        high = spec.high if math.isfinite(spec.high) else 10.0
        return rng.uniform(low - 0.1 * (high - low), high + 0.1 * (high - low))

    rows: list[tuple[float, ...]] = [tuple(v for _ in pools) for v in SPECIALS]
    while len(rows) < n:
        share = rng.choice((0.0, 0.5, 0.9))
        rows.append(tuple(rng.choice(pool) if rng.random() < share else uniform(i)
                          for i, pool in enumerate(pools)))
    return rows


def encode(rows: Sequence[tuple[float, ...]]) -> str:
    """One line of hex floats per observation."""
    return "".join(" ".join(float.hex(v) for v in row) + "\n" for row in rows)


def canonical(answer: Answer) -> str:
    """An answer as exact text: ints as digits, floats as Python hex (sign of zero kept)."""
    if isinstance(answer, tuple):
        return " ".join(float.hex(v) for v in answer)
    if isinstance(answer, float):
        return float.hex(answer)
    return str(answer)


def parse_line(line: str, kind: str) -> str:
    """A line printed by a driver, re-read and put in ``canonical`` form."""
    if kind in ("discrete", "classes"):
        return str(int(line))
    values = tuple(float.fromhex(v) for v in line.split())
    return canonical(values if kind == "continuous" else values[0])


def expected(policy: Policy, rows: Sequence[tuple[float, ...]]) -> list[str]:
    """The reference answers."""
    program = resolve(policy)
    return [canonical(act(program, row)) for row in rows]


PY_DRIVER = """
import runpy, sys
module = runpy.run_path("policy.py")
act = module["act"]
out = []
for line in sys.stdin:
    answer = act([float.fromhex(v) for v in line.split()])
    if isinstance(answer, tuple):
        out.append(" ".join(float.hex(v) for v in answer))
    elif isinstance(answer, float):
        out.append(float.hex(answer))
    else:
        out.append(str(answer))
sys.stdout.write("\\n".join(out) + "\\n")
"""


def run_python(policy: Policy, rows: Sequence[tuple[float, ...]],
               files: dict[str, str] | None = None) -> list[str]:
    """Answers of the emitted module, run with ``python -I -S`` (stdlib only, no dtcc)."""
    files = files or render(policy, "python")
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in files.items():
            (Path(tmp) / name).write_text(text, encoding="utf-8")
        done = subprocess.run([sys.executable, "-I", "-S", "-c", PY_DRIVER], cwd=tmp,
                              input=encode(rows), capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    kind = policy.program.outputs.kind
    return [parse_line(line, kind) for line in done.stdout.splitlines()]


def c_driver(kind: str, act: str = "policy_act") -> str:
    """A C99 main that reads hex floats with strtod and prints answers exactly (%a).

    ``act`` is the emitted function: ``policy_act``, or ``policy_predict`` for tabular models.
    """
    continuous = """double out[POLICY_N_OUTPUTS];
        int j;
        policy_act(obs, out);
        for (j = 0; j < POLICY_N_OUTPUTS; j++) {
            printf(j ? " %a" : "%a", out[j]);
        }
        printf("\\n");"""
    call = {"continuous": continuous, "regression": f'printf("%a\\n", {act}(obs));'}.get(
        kind, f'printf("%d\\n", {act}(obs));')
    return f"""#include <stdio.h>
#include <stdlib.h>
#include "policy.h"

int main(void)
{{
    char token[128];
    double obs[POLICY_N_INPUTS];
    for (;;) {{
        int i;
        for (i = 0; i < POLICY_N_INPUTS; i++) {{
            if (scanf("%127s", token) != 1) {{
                return 0;
            }}
            obs[i] = strtod(token, NULL);
        }}
        {{
        {call}
        }}
    }}
}}
"""


def run_c(policy: Policy, rows: Sequence[tuple[float, ...]], sanitize: bool = False,
          files: dict[str, str] | None = None) -> list[str]:
    """Answers of the emitted C, built with gcc's strictest C99 flags into a driver."""
    files = files or render(policy, "c")
    kind = policy.program.outputs.kind
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in files.items():
            (Path(tmp) / name).write_text(text, encoding="utf-8")
        act = "policy_predict" if policy.program.task_kind == "tabular" else "policy_act"
        (Path(tmp) / "driver.c").write_text(c_driver(kind, act), encoding="utf-8")
        flags = [*GCC_FLAGS, *(SANITIZE if sanitize else ("-O2",))]
        build = subprocess.run(["gcc", *flags, "driver.c", "policy.c", "-o", "driver", "-lm"],
                               cwd=tmp, capture_output=True, text=True, timeout=120)
        assert build.returncode == 0, build.stderr
        env = {"ASAN_OPTIONS": "detect_leaks=0:abort_on_error=0",
               "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1"}
        done = subprocess.run([str(Path(tmp) / "driver")], cwd=tmp, input=encode(rows),
                              capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 0 and not done.stderr, done.stderr
    return [parse_line(line, kind) for line in done.stdout.splitlines()]


def first_difference(got: list[str], want: list[str],
                     rows: Sequence[tuple[float, ...]]) -> str | None:
    """A readable description of the first mismatch, or None when all agree."""
    if len(got) != len(want):
        return f"{len(got)} answers for {len(want)} observations"
    for row, g, w in zip(rows, got, want, strict=True):
        if g != w:
            return f"observation {row}: emitted {g}, reference {w}"
    return None
