"""A compiled team, driven through magent2 for real, scores what ``dtcc test`` reports.

Issue 24, item 7. A hand-written team that fights (attack an adjacent enemy, else chase the
enemies in view, else head for the enemies' half of the minimap; two variants, alternating
by agent) is saved as ``*.team.json``, compiled by ``dtcc compile`` to C (built with gcc's
strict flags) and to Python (run with ``python -I -S``, standard library only), and each
compiled program plays Battlefield itself: this module steps magent2's PettingZoo
``battlefield_v5.parallel_env`` (the thesis' arguments, written out here), sends every live
blue agent's raw 13×13×9 observation and the two live counts (live blues, live reds) to the
program through a pipe, and plays the actions it answers. Red plays dtcc's test stream,
re-derived here from its definition: episode ``e`` of ``--seed S`` is child ``e`` of
``SeedSequence(S, spawn_key=(2,))``; its Generator draws the reset seed, then the
exploration uniforms and the random-team actions (unused by a team with trees), then the
red actions, one row per step, red ``k`` taking column ``k`` while it lives.

Asserted, exactly: every episode (each blue agent's return, kills, whether all red died,
steps) equals the PettingZoo evaluator's greedy test episode of the team file (the
reference interpreter's path), and the Table 6.5 figures of those episodes equal what
``dtcc test --json`` prints (the native engine, ``auto``) for the same seed, episodes and
``--max-cycles``. Three of the four episodes end with red wiped out, one at the time limit.
The live enemies count goes from 12 to 0 and changes what the team does (one enemy in view
is a local density under 0.1 out of 12, not out of 10): a team program that ignored it
would play other episodes. Random red kills no blue in these episodes, so the live allies
count stays 12 (``test_emit.py`` checks the compiled features for any counts).
"""

from __future__ import annotations

import json
import shutil
import struct
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("magent2")

from magent2.environments import battlefield_v5  # noqa: E402

from dtcc.cli import main  # noqa: E402
from dtcc.kinds.team.evaluate import TeamEvaluator  # noqa: E402
from dtcc.kinds.team.iql import IQLParams  # noqa: E402
from dtcc.kinds.team.reference import rule_team  # noqa: E402
from dtcc.kinds.team.team import load_team  # noqa: E402
from dtcc.kinds.team.testing import Counting  # noqa: E402
from dtcc.tasks.battlefield import BATTLEFIELD_ENV  # noqa: E402

THESIS = {"map_size": 80, "minimap_mode": True, "step_reward": -0.005, "dead_penalty": -0.1,
          "attack_penalty": -0.1, "attack_opponent_reward": 0.9, "extra_features": False}
"""Table 6.3's environment arguments (magent2's own defaults differ)."""

BLUE = tuple(f"blue_{i}" for i in range(12))
RED = tuple(f"red_{i}" for i in range(12))
N_ACTIONS = 21
SEED, EPISODES, CYCLES = 4, 4, 500
GCC = ("gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")


# --- the team: dtcc's hand-written rule that fights (dtcc.kinds.team.reference) -------


@pytest.fixture(scope="module")
def team_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The fighting team as ``fighters.team.json``."""
    path = tmp_path_factory.mktemp("compiled_team") / "fighters.team.json"
    rule_team(CYCLES).save(path)
    return path


# --- the compiled programs, behind one pipe protocol -------------------------------------

_MAIN = r"""
#include <stdint.h>
#include <stdio.h>
#include "squad.h"
/* Per step: int32 n, allies, enemies; n int32 agent indices; n raw observations as
 * float32; answers the n actions on one line. n < 0 or end of input: stop. */
int main(void)
{
    static float raw[SQUAD_N_AGENTS][SQUAD_N_INPUTS];
    static double obs[SQUAD_N_INPUTS];
    int32_t head[3], who[SQUAD_N_AGENTS];
    int i, j;
    while (fread(head, sizeof head[0], 3, stdin) == 3 && head[0] >= 0) {
        if (head[0] > SQUAD_N_AGENTS
            || fread(who, sizeof who[0], (size_t)head[0], stdin) != (size_t)head[0]
            || fread(raw, sizeof raw[0], (size_t)head[0], stdin) != (size_t)head[0]) {
            return 1;
        }
        for (i = 0; i < head[0]; i++) {
            for (j = 0; j < SQUAD_N_INPUTS; j++) {
                obs[j] = (double)raw[i][j];
            }
            printf("%d ", squad_act(who[i], obs, head[1], head[2]));
        }
        printf("\n");
        fflush(stdout);
    }
    return 0;
}
"""

_DRIVER = """\
import array, struct, sys
sys.path.insert(0, sys.argv[1])
import squad
size = squad.N_INPUTS
read, write = sys.stdin.buffer.read, sys.stdout.write
while True:
    head = read(12)
    if len(head) < 12:
        break
    n, allies, enemies = struct.unpack("=3i", head)
    if n < 0:
        break
    who = struct.unpack("=%di" % n, read(4 * n))
    raw = array.array("f")
    raw.frombytes(read(4 * n * size))
    acts = [squad.act(k, raw[i * size:(i + 1) * size], allies, enemies)
            for i, k in enumerate(who)]
    write(" ".join(map(str, acts)) + "\\n")
    sys.stdout.flush()
"""


def _compile(team_file: Path, target: str, out: Path) -> None:
    assert main(["compile", str(team_file), "--target", target, "--out-dir", str(out),
                 "--name", "squad"]) == 0


@pytest.fixture(scope="module")
def c_team(team_file: Path) -> list[str]:
    """The C team with a pipe ``main``, built by gcc: its command line."""
    if shutil.which("gcc") is None:
        pytest.skip("needs gcc")
    out = team_file.parent / "c"
    _compile(team_file, "c", out)
    (out / "main.c").write_text(_MAIN)
    subprocess.run([*GCC, "-o", str(out / "team"), str(out / "main.c"), str(out / "squad.c")],
                   check=True, capture_output=True, timeout=120)
    return [str(out / "team")]


@pytest.fixture(scope="module")
def python_team(team_file: Path) -> list[str]:
    """The Python team under an interpreter with no site packages: its command line."""
    out = team_file.parent / "python"
    _compile(team_file, "python", out)
    (out / "driver.py").write_text(_DRIVER)
    return [sys.executable, "-I", "-S", str(out / "driver.py"), str(out)]


class Program:
    """A compiled team in a child process: raw observations and live counts in, actions out."""

    def __init__(self, command: list[str]) -> None:
        self.proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE)

    def __call__(self, who: list[int], raw: np.ndarray, allies: int, enemies: int) -> list[int]:
        """The actions of team agents ``who`` for their observations ``raw``."""
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(struct.pack(f"=3i{len(who)}i", len(who), allies, enemies, *who)
                              + np.ascontiguousarray(raw, dtype=np.float32).tobytes())
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        assert line, f"the compiled team stopped (exit {self.proc.poll()})"
        return [int(v) for v in line.split()]

    def close(self) -> None:
        """Stop the child and check that it ended cleanly."""
        assert self.proc.stdin is not None
        self.proc.stdin.write(struct.pack("=3i", -1, 0, 0))
        self.proc.stdin.close()
        assert self.proc.wait(timeout=30) == 0


# --- magent2 stepped here: the compiled team against dtcc's red test stream ---------------


@dataclass(frozen=True)
class Episode:
    """What one test episode gives (``EpisodeResult``'s fields)."""

    returns: tuple[float, ...]
    kills: int
    completed: bool
    steps: int


def _test_stream(seed: int, episodes: int) -> Iterator[np.random.Generator]:
    """One Generator per test episode: dtcc's test stream, ``spawn_key=(2,)``."""
    for child in np.random.SeedSequence(seed, spawn_key=(2,)).spawn(episodes):
        yield np.random.default_rng(child)


def _episode(env: Any, team: Program, rng: np.random.Generator, cycles: int) -> Episode:
    reset_seed = int(rng.integers(2**31))
    size = (cycles + 1, len(BLUE))
    rng.random(size)  # exploration uniforms (none: learning is off)
    rng.integers(N_ACTIONS, size=size)  # a random team's actions (every agent has a tree)
    reds = rng.integers(N_ACTIONS, size=(cycles + 1, len(RED))).tolist()
    obs, _ = env.reset(seed=reset_seed)
    returns, kills, steps = [0.0] * len(BLUE), 0, 0
    while env.agents:
        blue = [i for i, a in enumerate(BLUE) if a in env.agents]
        red = [k for k, a in enumerate(RED) if a in env.agents]
        chosen = team(blue, np.stack([obs[BLUE[i]] for i in blue]), len(blue), len(red))
        actions = {BLUE[i]: a for i, a in zip(blue, chosen, strict=True)}
        actions.update({RED[k]: reds[steps][k] for k in red})
        obs, rewards, terminated, _, _ = env.step(actions)
        for i in blue:
            returns[i] += float(rewards[BLUE[i]])
        kills += sum(bool(terminated[RED[k]]) for k in red)
        steps += 1
    return Episode(tuple(returns), kills, kills == len(RED), steps)


def _play(command: list[str], seed: int, episodes: int, cycles: int) -> list[Episode]:
    assert THESIS == dict(BATTLEFIELD_ENV)
    env = battlefield_v5.parallel_env(**THESIS, max_cycles=cycles)
    team = Program(command)
    try:
        played = [_episode(env, team, rng, cycles) for rng in _test_stream(seed, episodes)]
    finally:
        env.close()
    team.close()
    return played


# --- what the team file scores: the PettingZoo evaluator, and `dtcc test` ---------------


def _figures(episodes: list[Episode]) -> dict[str, float]:
    """Table 6.5's figures (``dtcc test --json``'s keys)."""
    kills = np.array([e.kills for e in episodes], dtype=np.float64)
    means = np.array([float(np.mean(e.returns)) for e in episodes])
    out = {"episodes": float(len(episodes)),
           "completed_share": float(np.mean([e.completed for e in episodes]))}
    for key, values in (("kills", kills), ("return", means)):
        out |= {f"{key}_mean": float(values.mean()), f"{key}_std": float(values.std()),
                f"{key}_best": float(values.max()), f"{key}_worst": float(values.min())}
    return out


@pytest.fixture(scope="module")
def reference(team_file: Path) -> list[Episode]:
    """The team file's greedy test episodes on the PettingZoo evaluator (the interpreter)."""
    team = load_team(team_file)
    evaluator = TeamEvaluator("battlefield", CYCLES, IQLParams())
    try:
        members = [evaluator.member(a.tree, Counting([a.leaves[i].action or 0
                                                      for i in sorted(a.leaves)], N_ACTIONS))
                   for a in team.agents]
        played = evaluator.play(members, np.random.SeedSequence(SEED, spawn_key=(2,)),
                                EPISODES, learn=False)
    finally:
        evaluator.close()
    return [Episode(r.returns, r.kills, r.completed, r.steps) for r in played]


@pytest.fixture(scope="module")
def reported(team_file: Path) -> dict[str, Any]:
    """What ``dtcc test --json`` prints for the same seed, episodes and cycles."""
    exe = shutil.which("dtcc") or str(Path(sys.executable).parent / "dtcc")
    out = subprocess.run([exe, "test", str(team_file), "--json",
                          "--seed", str(SEED), "--episodes", str(EPISODES), "--max-cycles",
                          str(CYCLES)], capture_output=True, text=True, check=True,
                         timeout=300)
    return dict(json.loads(out.stdout))


def _check(played: list[Episode], reference: list[Episode], reported: dict[str, Any]) -> None:
    assert played == reference
    figures = _figures(played)
    assert {k: reported[k] for k in figures} == figures
    assert reported["seed"] == SEED and reported["episodes"] == EPISODES
    steps = sorted(e.steps for e in played)  # red wiped out early, and the time limit
    assert figures["completed_share"] > 0 and steps[0] < CYCLES == steps[-1]


@pytest.mark.e2e
@pytest.mark.c_lang
def test_compiled_c_team_scores_what_dtcc_test_reports(
        c_team: list[str], reference: list[Episode], reported: dict[str, Any]) -> None:
    """The C team choosing blue's actions in magent2: the same episodes, the same figures."""
    _check(_play(c_team, SEED, EPISODES, CYCLES), reference, reported)


@pytest.mark.e2e
def test_compiled_python_team_scores_what_dtcc_test_reports(
        python_team: list[str], reference: list[Episode], reported: dict[str, Any]) -> None:
    """The same for the standard-library Python team."""
    _check(_play(python_team, SEED, EPISODES, CYCLES), reference, reported)
