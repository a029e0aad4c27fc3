"""Recorded ALE frames and small pipelines shared by the vision tests."""

from __future__ import annotations

import functools
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from dtcc.ir import interpret
from dtcc.ir.nodes import Action, Compare, Const, Leaf, Split, Var
from dtcc.kinds.vision.gp import GPParams, random_tree
from dtcc.kinds.vision.pipeline import make_policy
from dtcc.kinds.vision.stage import SCALE, VisionStage, quantise
from dtcc.policy import Policy
from dtcc.tasks.atari import action_names, atari_task, make_env

GCC_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2")


@functools.lru_cache(maxsize=8)
def recorded(env_id: str, n: int, seed: int = 0) -> tuple[np.ndarray, ...]:
    """``n`` frames of random play (all minimal actions), episodes restarted as they end."""
    env = make_env(env_id)
    rng = np.random.default_rng(seed)
    frame, _ = env.reset(seed=seed)
    frames = []
    while len(frames) < n:
        frames.append(frame)
        frame, _, term, trunc, _ = env.step(int(rng.integers(env.action_space.n)))
        if term or trunc:
            frame, _ = env.reset(seed=int(rng.integers(2 ** 31)))
    env.close()
    return tuple(frames)


def colour_kernel(rgb_weights: tuple[float, float, float]) -> np.ndarray:
    """A 5 x 5 x 3 kernel responding to one colour mix everywhere in its window."""
    w = np.zeros((5, 5, 3))
    w[:, :, :] = rgb_weights
    return np.rint(w * SCALE).astype(np.int64)


def random_stage(seed: int, k: int = 2) -> VisionStage:
    rng = np.random.default_rng(seed)
    return VisionStage(quantise(rng.normal(0.0, 0.1, k * 75), k))


def pipeline(env_id: str, stage: VisionStage, tree_seed: int = 0) -> Policy:
    task = atari_task(env_id)
    p = GPParams(n_inputs=2 * stage.k, n_actions=task.n_actions)
    tree = random_tree(np.random.default_rng(tree_seed), p, full=True)
    env = make_env(env_id)
    names = action_names(env, task.n_actions)
    env.close()
    return make_policy(stage, tree, env_id, names, {}, {"seed": 0})


def paddle_tree() -> Split:
    """Pong: go up (RIGHT) when the ball is above the paddle, else down (LEFT)."""
    return Split(Compare("<", Var(3), Var(1)), Leaf(0, Action(2)),
                 Split(Compare(">", Var(3), Const(0.5)), Leaf(1, Action(3)), Leaf(2, Action(0))))


def reference(policy: Policy, frames: tuple[np.ndarray, ...], dense: bool = True) -> list[str]:
    """``x0 y0 ... action`` per frame by numpy and the IR interpreter.

    ``dense``: the 75-tap definition; otherwise the training path (the sparse scanner, equal
    to the definition by ``test_stage``).
    """
    from dtcc.kinds.vision.pipeline import pipeline_parts

    stage, tree = pipeline_parts(policy)
    scanner = stage.scanner(frames[0])
    out = []
    for f in frames:
        coords = stage.coordinates(f) if dense else scanner.coordinates(f)
        leaf = interpret(tree, [float(c) for c in coords])
        assert isinstance(leaf.output, Action)
        out.append(" ".join(str(c) for c in (*coords, leaf.output.k)))
    return out


PY_DRIVER = """
import sys
sys.path.insert(0, sys.argv[1])
import {name} as pipeline
data = sys.stdin.buffer.read()
size = 210 * 160 * 3
for start in range(0, len(data), size):
    frame = data[start:start + size]
    coords = pipeline.features(frame)
    print(" ".join(str(c) for c in (*coords, pipeline.act(frame))))
"""

C_DRIVER = """
#include <stdio.h>
#include "{name}.h"
static unsigned char frame[210 * 160 * 3];
int main(void)
{{
    int c[{name_upper}_N_INPUTS];
    int i;
    while (fread(frame, 1, sizeof frame, stdin) == sizeof frame) {{
        {name}_features(frame, c);
        for (i = 0; i < {name_upper}_N_INPUTS; ++i) {{
            printf("%d ", c[i]);
        }}
        printf("%d\\n", {name}_act(frame));
    }}
    return 0;
}}
"""


def run_python(files: dict[str, str], name: str, frames: tuple[np.ndarray, ...]) -> list[str]:
    with tempfile.TemporaryDirectory() as tmp:
        for file, text in files.items():
            (Path(tmp) / file).write_text(text, encoding="utf-8")
        done = subprocess.run([sys.executable, "-I", "-S", "-c", PY_DRIVER.format(name=name),
                               tmp], input=b"".join(f.tobytes() for f in frames),
                              capture_output=True, timeout=600)
    assert done.returncode == 0, done.stderr.decode()
    return done.stdout.decode().splitlines()


def run_c(files: dict[str, str], name: str, frames: tuple[np.ndarray, ...]) -> list[str]:
    with tempfile.TemporaryDirectory() as tmp:
        for file, text in files.items():
            (Path(tmp) / file).write_text(text, encoding="utf-8")
        (Path(tmp) / "driver.c").write_text(C_DRIVER.format(name=name,
                                                            name_upper=name.upper()))
        build = subprocess.run(["gcc", *GCC_FLAGS, "driver.c", f"{name}.c", "-o", "driver"],
                               cwd=tmp, capture_output=True, text=True, timeout=120)
        assert build.returncode == 0, build.stderr
        done = subprocess.run([str(Path(tmp) / "driver")], input=b"".join(
            f.tobytes() for f in frames), capture_output=True, timeout=600)
    assert done.returncode == 0, done.stderr.decode()
    return done.stdout.decode().splitlines()
