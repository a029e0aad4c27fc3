"""Compiled teams run for real (Python ``-I -S``, gcc C99) against the reference.

Recorded magent2 observations go through the emitted feature stage and every agent's
tree; features must equal ``reference_features`` bit for bit and actions must equal the
IR interpreter's leaf on the reference features.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from dtcc.emit import render
from dtcc.ir.interpret import interpret
from dtcc.ir.nodes import Action
from dtcc.kinds.team.team import load_team, resolved_trees
from dtcc.tasks.battlefield_features import reference_features

GCC = ("gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")


def _expected(team_file: Path, recorded: list) -> tuple[list[list[float]], list[list[int]]]:
    trees = resolved_trees(load_team(team_file))
    feats, actions = [], []
    for obs, allies, enemies in recorded:
        x = reference_features(obs.ravel().tolist(), allies, enemies)
        feats.append(x)
        leaves = [interpret(tree, x) for tree in trees]
        actions.append([leaf.output.k for leaf in leaves if isinstance(leaf.output, Action)])
    return feats, actions


def _cases(recorded: list) -> list[dict]:
    return [{"obs": [float(v) for v in o.ravel()], "allies": a, "enemies": e}
            for o, a, e in recorded]


@pytest.mark.e2e
def test_python_module_agrees(team_file: Path, recorded: list, tmp_path: Path) -> None:
    files = render(load_team(team_file), "python", "squad")
    (tmp_path / "squad.py").write_text(files["squad.py"])
    (tmp_path / "cases.json").write_text(json.dumps(_cases(recorded)))
    driver = ("import json, sys\nsys.path.insert(0, sys.argv[1])\nimport squad\n"
              "cases = json.load(open(sys.argv[2]))\n"
              "print(json.dumps([[[v.hex() for v in squad.features(c['obs'], c['allies'], "
              "c['enemies'])], [squad.act(k, c['obs'], c['allies'], c['enemies']) "
              "for k in range(12)]] for c in cases]))\n")
    out = subprocess.run([sys.executable, "-I", "-S", "-c", driver, str(tmp_path),
                          str(tmp_path / "cases.json")], capture_output=True, text=True,
                         check=True, timeout=120)
    got = json.loads(out.stdout)
    feats, actions = _expected(team_file, recorded)
    assert [[float.fromhex(v) for v in g[0]] for g in got] == feats
    assert [g[1] for g in got] == actions


_MAIN = r"""
#include <stdio.h>
#include "squad.h"
int main(void)
{
    static double obs[SQUAD_N_INPUTS];
    double x[SQUAD_N_FEATURES];
    int allies, enemies, i, k;
    while (scanf("%d %d", &allies, &enemies) == 2) {
        for (i = 0; i < SQUAD_N_INPUTS; i++) {
            if (scanf("%lf", &obs[i]) != 1) return 1;
        }
        squad_features(obs, allies, enemies, x);
        for (i = 0; i < SQUAD_N_FEATURES; i++) printf("%a ", x[i]);
        for (k = 0; k < SQUAD_N_AGENTS; k++) printf("%d ", squad_act(k, obs, allies, enemies));
        printf("\n");
    }
    return 0;
}
"""


@pytest.mark.c_lang
@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_c_source_agrees(team_file: Path, recorded: list, tmp_path: Path) -> None:
    files = render(load_team(team_file), "c", "squad")
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "main.c").write_text(_MAIN)
    subprocess.run([*GCC, "-o", str(tmp_path / "run"), str(tmp_path / "main.c"),
                    str(tmp_path / "squad.c")], check=True, capture_output=True, timeout=120)
    lines = [f"{c['allies']} {c['enemies']} " + " ".join(v.hex() for v in c["obs"])
             for c in _cases(recorded)]
    out = subprocess.run([str(tmp_path / "run")], input="\n".join(lines) + "\n",
                         capture_output=True, text=True, check=True, timeout=120)
    feats, actions = _expected(team_file, recorded)
    rows = [line.split() for line in out.stdout.splitlines()]
    assert [[float.fromhex(v) for v in r[:34]] for r in rows] == feats
    assert [[int(v) for v in r[34:]] for r in rows] == actions


def test_rule_sheet_has_a_section_per_agent(team_file: Path) -> None:
    sheet = render(load_team(team_file), "markdown", "squad")["squad.md"]
    assert sheet.count("\n## blue_") + sheet.count("\n## blue\\_") == 12
    assert sheet.count("Role: mostly") == 12 and "coverage" in sheet
