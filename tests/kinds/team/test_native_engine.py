"""The native Battlefield engine plays magent2's game: lockstep replay against the real one.

For one seed and the same actions, ``dtcc.kinds.team.native.engine`` and magent2 0.3.4's
``battlefield_v5.parallel_env`` (the PettingZoo backend's environment, Table 6.3 arguments)
must agree at every step on: the agents the wrapper lists, each one's reward (the same
double), termination and truncation, every live agent's id and square, every listed agent's
raw 13×13×9 observation (bit for bit: walls, presence, hp, both minimaps, coordinates), and
the 34 features of the live agents of both teams, which the engine computes straight from
its state and which must equal, bit for bit, the feature stage's on magent2's observations.

The installed ``libmagent.so`` is built without OpenMP (no ``omp``/``GOMP`` symbol), so its
attacks resolve in the shuffled order on one thread whatever ``OMP_NUM_THREADS`` says; the
variable is set to 1 anyway. Policies: uniform random, all-attack (one team attacks blindly
while the other chases it), both teams chasing, blue hunting a random red team (the
training setting), both teams bunching at the wall gaps, and blue sweeping a standing red
team (games that end before the time limit). The mutation tests prove the replay can fail.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")
pytest.importorskip("magent2")
pytest.importorskip("numba")

from dtcc.kinds.team.native.engine import (  # noqa: E402
    DEAD,
    GROUP,
    M_RNG,
    Engine,
    minstd_next,
)
from dtcc.kinds.team.native.engine import _shuffle as shuffle  # noqa: E402
from dtcc.kinds.team.native.rules import Rules, battlefield_layout, minstd_seed  # noqa: E402
from dtcc.tasks.battlefield import BATTLEFIELD_ENV, get_task  # noqa: E402
from dtcc.tasks.battlefield_features import battlefield_features  # noqa: E402

Policy = Callable[[np.random.Generator, Engine], np.ndarray]

_RULES = Rules()
_MOVES = np.array(_RULES.moves)
_ATTACK_AT = np.zeros((3, 3), dtype=np.int64)
for _k, (_dx, _dy) in enumerate(_RULES.attacks):
    _ATTACK_AT[_dy + 1, _dx + 1] = 13 + _k
_GAPS = ((np.array([35, 47]), np.array([36, 46])),   # red: the left wall's gap
         (np.array([44, 32]), np.array([45, 31])))   # blue: the right wall's gap


def _scripted(rng: np.random.Generator, eng: Engine, goals: np.ndarray, eps: float,
              fight: np.ndarray) -> np.ndarray:
    """Attack a random adjacent enemy (where ``fight``), else step towards ``goals[i]``."""
    pos, alive = eng.positions, eng.alive
    group = eng.s["ag"][:, GROUP]
    n = len(pos)
    d = pos[None, :, :] - pos[:, None, :]
    adjacent = (alive[None, :] & (group[None, :] != group[:, None])
                & (np.abs(d).max(axis=2) == 1))
    score = np.where(adjacent, rng.random((n, n)), -1.0)
    target = score.argmax(axis=1)
    dd = d[np.arange(n), target].clip(-1, 1)
    attack = _ATTACK_AT[dd[:, 1] + 1, dd[:, 0] + 1]
    cand = pos[:, None, :] + _MOVES[None, :, :]
    dist = np.abs(cand - goals[:, None, :]).sum(axis=2) + rng.random((n, 13)) * 0.5
    chosen = np.where(fight & (score.max(axis=1) >= 0), attack, dist.argmin(axis=1))
    return np.where(rng.random(n) < eps, rng.integers(21, size=n), chosen)


def _nearest_foe(eng: Engine) -> np.ndarray:
    """Each agent's nearest live enemy square (Manhattan), or its own square if none."""
    pos, alive = eng.positions, eng.alive
    group = eng.s["ag"][:, GROUP]
    dist = np.abs(pos[None, :, :] - pos[:, None, :]).sum(axis=2).astype(np.float64)
    dist[~(alive[None, :] & (group[None, :] != group[:, None]))] = np.inf
    best = dist.argmin(axis=1)
    return np.where(np.isfinite(dist.min(axis=1))[:, None], pos[best], pos)


def chase(eps: float) -> Policy:
    """Both teams chase their nearest enemy and attack when adjacent."""
    def policy(rng: np.random.Generator, eng: Engine) -> np.ndarray:
        return _scripted(rng, eng, _nearest_foe(eng), eps, np.ones(len(eng.alive), bool))
    return policy


def random_policy(rng: np.random.Generator, eng: Engine) -> np.ndarray:
    """Uniform over the 21 actions for everyone."""
    return rng.integers(21, size=len(eng.alive))


def all_attack(attacker: int) -> Policy:
    """Team ``attacker`` only attacks (random directions); the other team chases it."""
    def policy(rng: np.random.Generator, eng: Engine) -> np.ndarray:
        acts = chase(0.05)(rng, eng)
        blind = eng.s["ag"][:, GROUP] == attacker
        return np.where(blind, rng.integers(13, 21, size=len(acts)), acts)
    return policy


def hunt(rng: np.random.Generator, eng: Engine) -> np.ndarray:
    """Blue chases (ε 0.02) a uniformly random red team: the training setting."""
    acts = chase(0.02)(rng, eng)
    red = eng.s["ag"][:, GROUP] == 0
    return np.where(red, rng.integers(21, size=len(acts)), acts)


def sweep(rng: np.random.Generator, eng: Engine) -> np.ndarray:
    """Blue chases with no noise; red mostly stands still: red is wiped out, the game ends."""
    acts = chase(0.0)(rng, eng)
    red = eng.s["ag"][:, GROUP] == 0
    still = np.where(rng.random(len(acts)) < 0.9, 6, rng.integers(21, size=len(acts)))
    return np.where(red, still, acts)


def gaps(which: int) -> Policy:
    """Both teams crowd one square of a wall gap (``which`` picks it), attacking when adjacent."""
    def policy(rng: np.random.Generator, eng: Engine) -> np.ndarray:
        group = eng.s["ag"][:, GROUP]
        goals = np.stack([_GAPS[g][which] for g in group]) + rng.integers(-1, 2, (len(group), 2))
        return _scripted(rng, eng, goals, 0.1, np.ones(len(group), bool))
    return policy


POLICIES: dict[str, Policy] = {
    "random": random_policy, "attack_red": all_attack(0), "attack_blue": all_attack(1),
    "chase": chase(0.1), "hunt": hunt, "sweep": sweep, "gaps0": gaps(0), "gaps1": gaps(1)}


def _compare(env: Any, eng: Engine, obs: dict[str, np.ndarray]) -> str | None:
    """The first difference between magent2 and the engine after a reset or a step."""
    names = env.possible_agents
    listed = np.flatnonzero(eng.listed)
    if sorted(obs) != sorted(names[i] for i in listed):
        return f"listed agents: {sorted(obs)} vs {[names[i] for i in listed]}"
    theirs = np.stack([obs[names[i]] for i in listed])
    if not np.array_equal(theirs, eng.observations(listed)):
        where = np.argwhere(theirs != eng.observations(listed))[0]
        return f"observation of {names[listed[where[0]]]} at {tuple(where[1:])}"
    alive = eng.alive
    for handle in env.env.get_handles():
        ids = env.env.get_agent_id(handle)
        mine = np.flatnonzero(alive & (eng.s["ag"][:, GROUP] == handle.value))
        if not np.array_equal(ids, mine):
            return f"live agents of group {handle.value}: {ids} vs {mine}"
        if not np.array_equal(env.env.get_pos(handle), eng.positions[mine]):
            return f"positions of group {handle.value}"
    return _compare_features(obs, eng, names)


def _compare_features(obs: dict[str, np.ndarray], eng: Engine, names: list[str]) -> str | None:
    """The engine's features ≡ the feature stage's on magent2's observations, both teams."""
    group = eng.s["ag"][:, GROUP]
    live = [np.flatnonzero(eng.alive & (group == g)) for g in range(2)]
    for g in range(2):
        if len(live[g]) == 0:
            continue
        allies, enemies = len(live[g]), len(live[1 - g])
        stage = battlefield_features(np.stack([obs[names[i]] for i in live[g]]),
                                     np.full(allies, allies), np.full(allies, enemies))
        mine = eng.features(live[g], allies, enemies)
        if not np.array_equal(stage.view(np.int64), mine.view(np.int64)):
            bad = np.argwhere(stage != mine)
            return f"features of group {g}: (agent, feature) {bad[:3].tolist()}"
    return None


def _compare_step(env: Any, eng: Engine, out: tuple[Any, ...]) -> str | None:
    """Rewards, terminations, truncations, then the state, after one step."""
    obs, rewards, terminated, truncated, _ = out
    names = env.possible_agents
    r, term = eng.rewards(), eng.terminated()
    for name, value in rewards.items():
        i = names.index(name)
        if value != float(r[i]):
            return f"reward of {name}: {value!r} vs {float(r[i])!r}"
        if terminated[name] != bool(term[i]):
            return f"termination of {name}: {terminated[name]} vs {bool(term[i])}"
        if truncated[name] != eng.truncated:
            return f"truncation of {name}"
    if set(rewards) != set(terminated) or set(rewards) != set(obs):
        return "reported agents differ between rewards, terminations and observations"
    return _compare(env, eng, obs)


def lockstep(env: Any, eng: Engine, seed: int, policy: Policy,
             rng: np.random.Generator) -> tuple[str | None, int, int]:
    """One episode in both; (first difference or None, steps, red agents killed)."""
    obs, _ = env.reset(seed=seed)
    eng.reset(seed)
    problem = _compare(env, eng, obs)
    steps = 0
    names = env.possible_agents
    while problem is None and env.agents:
        actions = policy(rng, eng)
        live = eng.alive
        out = env.step({names[i]: int(actions[i]) for i in range(len(names)) if live[i]})
        eng.step(actions)
        steps += 1
        problem = _compare_step(env, eng, out)
        if problem is None and not env.agents and not (eng.done or eng.truncated):
            problem = "magent2 ended the episode, the engine did not"
    if problem is None and (eng.done or eng.truncated) and env.agents:
        problem = "the engine ended the episode, magent2 did not"
    if problem is not None:
        problem = f"seed {seed}, step {steps}: {problem}"
    return problem, steps, int((eng.s["ag"][:12, DEAD] != 0).sum())


@pytest.fixture(scope="module")
def env() -> Any:
    """The PettingZoo backend's environment (Table 6.3 arguments, 500 cycles)."""
    made = get_task("battlefield", 500).make_env()
    yield made
    made.close()


def _replay(env: Any, eng: Engine, episodes: int,
            first_seed: int) -> tuple[list[str], dict[str, int]]:
    """``episodes`` lockstep episodes cycling through the policies; problems and totals."""
    problems: list[str] = []
    totals = {"episodes": 0, "steps": 0, "kills": 0, "ended": 0}
    names = list(POLICIES)
    for e in range(episodes):
        name = names[e % len(names)]
        seed = int(np.random.default_rng([first_seed, e]).integers(2**31))
        problem, steps, kills = lockstep(env, eng, seed, POLICIES[name],
                                         np.random.default_rng([first_seed, e, 1]))
        if problem is not None:
            problems.append(f"{name}: {problem}")
        totals["episodes"] += 1
        totals["steps"] += steps
        totals["kills"] += kills
        totals["ended"] += steps < 500
    return problems, totals


def test_layout_is_generate_maps(env: Any) -> None:
    """Walls (border included) and the 24 starting squares are magent2's."""
    env.reset(seed=1)
    layout = battlefield_layout(80)
    walls = {tuple(w) for w in env.env._get_walls_info().tolist()}
    assert walls == set(layout.walls)
    for handle in env.env.get_handles():
        mine = [(x, y) for x, y, g in layout.agents if g == handle.value]
        assert [tuple(p) for p in env.env.get_pos(handle).tolist()] == mine
    assert layout.group_size(0) == layout.group_size(1) == 12


def test_rules_are_the_thesis_arguments() -> None:
    """Moves and attacks in Table 6.2's order, and the reward terms of BATTLEFIELD_ENV."""
    assert Rules.from_env(BATTLEFIELD_ENV, 500) == _RULES
    assert _RULES.moves[0] == (0, -2) and _RULES.moves[6] == (0, 0)
    assert _RULES.moves[12] == (0, 2) and len(_RULES.moves) == 13
    assert _RULES.attacks == ((-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1),
                              (1, 1))
    env = get_task("battlefield", 500).make_env()
    assert env.action_space("blue_0").n == len(_RULES.moves) + len(_RULES.attacks)
    env.close()


_MINSTD_CPP = r"""
#include <cstdio>
#include <random>
int main(int argc, char **argv) {
    for (int a = 1; a < argc; a++) {
        int seed = atoi(argv[a]);
        std::default_random_engine engine;
        engine.seed((unsigned long)seed);
        for (int k = 0; k < 20; k++) printf("%lu ", (unsigned long)engine());
        int order[12];
        for (int i = 0; i < 12; i++) order[i] = i;
        for (int i = 0; i < 12; i++) {
            int j = (int)engine() % (i + 1);
            std::swap(order[i], order[j]);
        }
        for (int i = 0; i < 12; i++) printf("%d ", order[i]);
        printf("\n");
    }
    return 0;
}
"""


@pytest.mark.skipif(shutil.which("g++") is None, reason="needs g++ (libstdc++)")
def test_minstd_is_libstdcxx_default_random_engine(tmp_path: Path) -> None:
    """The seed rule, the stream and the shuffle against libstdc++'s own engine."""
    source = tmp_path / "minstd.cc"
    source.write_text(_MINSTD_CPP)
    subprocess.run(["g++", "-O1", "-o", str(tmp_path / "minstd"), str(source)], check=True)
    seeds = [0, 1, 2, 12345, 2**31 - 2, 2**31 - 1, -1, -7, -(2**31), 987654321]
    lines = subprocess.run([str(tmp_path / "minstd"), *map(str, seeds)], check=True,
                           capture_output=True, text=True).stdout.splitlines()
    eng = Engine()
    for seed, line in zip(seeds, lines, strict=True):
        x = minstd_seed(seed)
        stream = []
        for _ in range(20):
            x = minstd_next(x)
            stream.append(x)
        eng.s["misc"][M_RNG] = x
        order = np.arange(12, dtype=np.int64)
        shuffle(order, 12, eng.s["misc"])
        assert [int(v) for v in line.split()] == stream + order.tolist(), seed


def test_lockstep_representative(env: Any) -> None:
    """Every policy, 3 episodes each, 500 cycles: the same game at every step."""
    problems, totals = _replay(env, Engine(), 3 * len(POLICIES), first_seed=2024)
    assert problems == []
    assert totals["kills"] > 20 and totals["ended"] >= 1, totals


@pytest.mark.slow
def test_lockstep_thousand_episodes(env: Any) -> None:
    """1 008 episodes (126 per policy): the same game at every step of every one."""
    problems, totals = _replay(env, Engine(), 1008, first_seed=7)
    print(f"lockstep: {totals}")
    assert problems == [], problems[:5]
    assert totals["episodes"] == 1008


def _first_problem(env: Any, eng: Engine, episodes: int) -> str | None:
    for e in range(episodes):
        name = list(POLICIES)[e % len(POLICIES)]
        problem, _, _ = lockstep(env, eng, 100 + e, POLICIES[name], np.random.default_rng(e))
        if problem is not None:
            return problem
    return None


@pytest.mark.parametrize("move, delta", [(0, (0, -1)), (3, (1, 0)), (11, (1, 2))])
def test_a_one_cell_move_change_is_caught(env: Any, move: int, delta: tuple[int, int]) -> None:
    """Moving one move's target by one square makes the replay fail."""
    moves = list(_RULES.moves)
    moves[move] = delta
    assert _first_problem(env, Engine(_RULES.with_moves(tuple(moves))), 2) is not None


def test_without_the_wrapper_first_step_the_replay_fails(env: Any) -> None:
    """Blue does play red's actions at the first step under magent2's PettingZoo wrapper."""
    from dataclasses import replace
    problem = _first_problem(env, Engine(replace(_RULES, wrapper_first_step=False)), 1)
    assert problem is not None and "step 1:" in problem


class _OffByOneSeed(Engine):
    """An engine whose attack shuffle starts one draw late."""

    def reset(self, seed: int) -> None:
        super().reset(seed)
        self.s["misc"][M_RNG] = minstd_next(int(self.s["misc"][M_RNG]))


def test_the_attack_order_matters(env: Any) -> None:
    """A shuffle one draw off makes fighting episodes differ: the order is reproduced."""
    eng = _OffByOneSeed()
    found = None
    for e in range(6):
        found, _, _ = lockstep(env, eng, 500 + e, chase(0.1), np.random.default_rng(e))
        if found is not None:
            break
    assert found is not None
