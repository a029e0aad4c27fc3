"""``[fitness] backend``: a team run and ``dtcc test`` give the same numbers on both backends.

End to end through the CLI: a short ``dtcc evolve`` of a tiny team config on ``native`` and
on ``pettingzoo`` leaves the same checkpoint state and the same ``best.team.json`` (its
in-run test included); ``dtcc test`` of a team (the compiled path, ``auto``) reports the
figures the PettingZoo path gives, for the evolved team, a team that fights (kills, leaf
coverage) and the random team. ``auto`` resolves to native here and the settings are
checked; the backend is not part of a run's identity, so a run resumes on the other one.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("magent2")
pytest.importorskip("numba")

from dtcc.cli import main  # noqa: E402
from dtcc.errors import ConfigError  # noqa: E402
from dtcc.ir.parse import parse  # noqa: E402
from dtcc.kinds.team import testing  # noqa: E402
from dtcc.kinds.team.backend import factory, resolve_backend  # noqa: E402
from dtcc.kinds.team.config import fingerprint, from_dict  # noqa: E402
from dtcc.kinds.team.evaluate import TeamEvaluator  # noqa: E402
from dtcc.kinds.team.iql import IQLParams  # noqa: E402
from dtcc.kinds.team.native.evaluate import NativeTeamEvaluator  # noqa: E402
from dtcc.kinds.team.team import Agent, Team, load_team  # noqa: E402
from dtcc.policy import LeafStats  # noqa: E402
from dtcc.tasks.battlefield import get_task  # noqa: E402
from tests.kinds.team.test_native_backend import _chain, fighting_plan  # noqa: E402

TINY = """\
[task]
kind = "team"
max_cycles = 40

[ge]
n_p = 3
genotype_length = 80

[team]
episodes = 2

[fitness]
backend = "{backend}"

[test]
episodes = 3
max_cycles = 60

[run]
seed = 5
generations = 1
"""


def _evolve(tmp: Path, backend: str) -> tuple[dict[str, Any], dict[str, Any], Path]:
    config = tmp / f"{backend}.toml"
    config.write_text(TINY.format(backend=backend))
    out = tmp / backend
    assert main(["evolve", str(config), "--out", str(out), "--quiet"]) == 0
    state = json.loads((out / "checkpoint.json").read_text())["state"]
    team = json.loads((out / "best.team.json").read_text())
    team["provenance"].pop("command")
    return state, team, out / "best.team.json"


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    tmp = tmp_path_factory.mktemp("backends")
    return {b: _evolve(tmp, b) for b in ("native", "pettingzoo")}


def test_evolve_gives_the_same_run_on_both_backends(runs: dict[str, Any]) -> None:
    native, pettingzoo = runs["native"], runs["pettingzoo"]
    assert native[0] == pettingzoo[0]
    assert native[1] == pettingzoo[1]
    assert len(native[0]["pops"]) == 12 and native[1]["metrics"]["episodes"] == 3


def _cli_test(capsys: pytest.CaptureFixture[str], path: Path, *extra: str) -> dict[str, Any]:
    assert main(["test", str(path), "--json", *extra]) == 0
    return dict(json.loads(capsys.readouterr().out))


def _fighter(team: Team) -> Team:
    """The team with every agent playing the chasing tree, its leaves set to fight."""
    task = team.task
    tree = parse(_chain(), task.signature)
    from dtcc.kinds.team.tree import FlatTree

    plan = fighting_plan(FlatTree(tree))
    leaves = {leaf: LeafStats(action) for leaf, action in plan.items()}
    return team.with_agents(tuple(Agent(a.name, tree, leaves) for a in team.agents))


def test_dtcc_test_is_native_and_equal(runs: dict[str, Any], capsys: pytest.CaptureFixture[str],
                                       tmp_path: Path) -> None:
    path = runs["native"][2]
    team = load_team(path)
    for extra in ((), ("--baseline", "random")):
        shown = _cli_test(capsys, path, "--episodes", "4", "--seed", "2", *extra)
        ref = (testing.test_random(team, 4, 2, backend="pettingzoo") if extra else
               testing.test_team(team, 4, 2, backend="pettingzoo")[0])
        assert {k: shown[k] for k in ref} == ref
    fighter = _fighter(team)
    native = testing.test_team(fighter, 3, 1, 500, backend="native")
    assert native == testing.test_team(fighter, 3, 1, 500, backend="pettingzoo")
    assert native[0]["kills_mean"] > 0 and sum(sum(v.values()) for v in native[1]) > 0
    file = tmp_path / "fighter.team.json"
    file.write_text(json.dumps(fighter.to_json()))
    shown = _cli_test(capsys, file, "--episodes", "3", "--seed", "1", "--max-cycles", "500")
    assert {k: shown[k] for k in native[0]} == native[0]


def test_auto_is_native_and_the_backend_is_checked(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DTCC_ALLOW_IMPORT", "magent2.environments.adversarial_pursuit_v4")
    task = get_task("battlefield", 10)
    assert resolve_backend("auto", task) == "native"
    assert resolve_backend("pettingzoo", task) == "pettingzoo"
    assert isinstance(factory("battlefield", 10, IQLParams()), NativeTeamEvaluator)
    pz = factory("battlefield", 10, IQLParams(), "pettingzoo")
    assert type(pz) is TeamEvaluator
    pz.close()
    pursuit = get_task("magent2.environments.adversarial_pursuit_v4:parallel_env", 4)
    assert resolve_backend("auto", pursuit) == "pettingzoo"
    with pytest.raises(ConfigError, match="fitness.backend"):
        resolve_backend("native", pursuit)
    with pytest.raises(ConfigError, match="fitness.backend"):
        from_dict({"task": {"kind": "team"}, "fitness": {"backend": "gym"}})


def test_the_backend_is_not_in_the_identity() -> None:
    a, b = (from_dict({"task": {"kind": "team"}, "fitness": {"backend": x}})
            for x in ("native", "pettingzoo"))
    assert fingerprint(a) == fingerprint(b) == fingerprint(from_dict({"task": {"kind": "team"}}))
    assert "[fitness]" not in fingerprint(a)
