"""The native team evaluator: :class:`TeamEvaluator`'s results from one numba call.

Same job, same result, same numbers: the episode seeds and every uniform are drawn here
from each episode's numpy Generator in ``run_episode``'s order (``EpisodeDraws``, a chunk of
steps at a time, for :data:`BATCH` episodes at once), the leaf tables start from
the same ``Learner.create`` draws, and ``dtcc.kinds.team.native.kernel.team_episodes``
plays all the episodes (``tests/kinds/team/test_native_backend.py`` asserts equality with
the PettingZoo path). Only Battlefield with the thesis' environment arguments has a native
engine. A member needs its IR tree (``member`` keeps it); one built without it falls back to
the PettingZoo path. Greedy play counts each leaf's decisions and hands them to the
learner's ``tally`` (the test's coverage).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from dtcc.ir.nodes import Tree
from dtcc.ir.treecache import TreeCache
from dtcc.kinds.team.draws import EpisodeDraws
from dtcc.kinds.team.episode import EpisodeResult, Member
from dtcc.kinds.team.evaluate import TeamEvaluator
from dtcc.kinds.team.iql import IQLParams, Learner
from dtcc.kinds.team.native.engine import Engine
from dtcc.kinds.team.native.kernel import team_episodes
from dtcc.kinds.team.native.rules import Rules, native_supported
from dtcc.kinds.team.tree import FlatTree
from dtcc.rl.native.lower import lower
from dtcc.tasks.battlefield import get_task
from dtcc.tasks.battlefield_features import BIN

__all__ = ["BATCH", "NativeMember", "NativeTeamEvaluator", "native_supported"]

BATCH: Final = 32
"""Episodes whose draws are held at once (a chunk of steps each): about 4.5 MB for 12 against
12, whatever the episodes' number and time limit."""


@dataclass(slots=True)
class NativeMember(Member):
    """A member that keeps its IR tree, which the kernel needs lowered."""

    ir: Tree | None = None


@dataclass(frozen=True)
class _Batch:
    """Some episodes' seeds and held draws, as the kernel reads them (``[episode, row, k]``).

    ``carry`` and ``pend_*`` keep the kernel's place in an episode whose rows ran out.
    """

    seeds: NDArray[np.int64]
    draws: list[EpisodeDraws]
    explore: NDArray[np.float64]
    wander: NDArray[np.int64]
    foes: NDArray[np.int64]
    first: NDArray[np.int64]
    carry: NDArray[np.int64]
    pend: tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]

    def refill(self, e: int) -> None:
        """Hold episode ``e``'s next chunk of draws."""
        d = self.draws[e]
        d.advance()
        n = len(d.explore.rows)
        self.explore[e, :n], self.wander[e, :n] = d.explore.rows, d.wander.rows
        self.foes[e, :n], self.first[e] = d.foes.rows, d.start


class NativeTeamEvaluator(TeamEvaluator):
    """:class:`TeamEvaluator` with the episodes played by the native kernel."""

    def __init__(self, task_id: str, max_cycles: int, params: IQLParams) -> None:
        self.task = get_task(task_id, max_cycles)
        if not native_supported(self.task):
            raise ValueError(f"no native engine for task {task_id!r} with these arguments")
        self.params = params
        self.tree = TreeCache(self.task.signature)
        self.engine = Engine(Rules.from_env(self.task.env, max_cycles))
        self._env: Any = None

    @property
    def env(self) -> Any:  # type: ignore[override]
        """The PettingZoo environment, made only if a fallback needs it."""
        if self._env is None:
            self._env = self.task.make_env()
        return self._env

    def close(self) -> None:
        """Release the fallback environment if one was made."""
        if self._env is not None:
            self._env.close()

    def member(self, tree: Tree, learner: Learner) -> Member:
        """A member that keeps its IR tree for the kernel."""
        return NativeMember(FlatTree(tree), learner, tree)

    def play(self, team: Sequence[Member], seeds: np.random.SeedSequence, episodes: int,
             learn: bool) -> list[EpisodeResult]:
        """``episodes`` episodes, episode ``e`` seeded by child ``e`` of ``seeds``."""
        if any(m.tree is not None and not (isinstance(m, NativeMember) and m.ir is not None)
               for m in team):
            return super().play(team, seeds, episodes, learn)
        trees = _pack([m.ir if isinstance(m, NativeMember) else None for m in team])
        tables = _tables(team, self.task.n_actions)
        seen = np.zeros(tables[0].shape[:2], np.int64)
        out: list[EpisodeResult] = []
        while len(out) < episodes:
            batch = self._batch(seeds.spawn(min(BATCH, episodes - len(out))), len(team))
            out += self._play(batch, trees, tables, seen, learn)
        self._finish(team, tables, seen, learn)
        return out

    def _batch(self, children: Sequence[np.random.SeedSequence], n_team: int) -> _Batch:
        """The children's episode seeds and first chunks, drawn as ``run_episode`` does."""
        seeds, draws = [], []
        for child in children:
            rng = np.random.default_rng(child)
            seeds.append(int(rng.integers(2**31)))
            draws.append(EpisodeDraws.of(rng, self.task))
        pend = (np.full(n_team, -1, np.int64), np.zeros(n_team, np.int64), np.zeros(n_team))
        return _Batch(np.array(seeds, np.int64), draws,
                      np.stack([d.explore.rows for d in draws]),
                      np.stack([d.wander.rows for d in draws]).astype(np.int64, copy=False),
                      np.stack([d.foes.rows for d in draws]).astype(np.int64, copy=False),
                      np.zeros(len(draws), np.int64), np.zeros(6, np.int64), pend)

    def _play(self, batch: _Batch, trees: tuple[Any, ...], tables: tuple[Any, Any, Any],
              seen: Any, learn: bool) -> list[EpisodeResult]:
        """The batch's episodes, refilling an episode's draws whenever the kernel asks."""
        n = len(batch.seeds)
        returns = np.zeros((n, len(batch.pend[0])))
        kills, steps, work = (np.zeros(n, np.int64) for _ in range(3))
        completed = np.zeros(n, np.bool_)
        s, p = self.engine.s, self.params
        e = 0
        while True:
            e = team_episodes(
                s["cell"], s["start_cell"], s["ag"], s["hp"], s["reward"], s["misc"],
                s["start"], s["numbers"], s["moves"], s["attacks"], s["order"], s["acts"],
                s["mask"], s["maps"], s["counts"], s["sums"], s["occ"], *trees, *tables,
                np.array([p.discount, p.epsilon_decay, p.epsilon_min]), seen, batch.seeds,
                batch.explore, batch.wander, batch.foes, batch.first, e, batch.carry,
                *batch.pend, learn, int(self.engine.rules.wrapper_first_step),
                self.task.max_cycles, self.engine.layout.group_size(0), BIN, returns, kills,
                completed, steps, work)
            if e == n:
                break
            batch.refill(e)
        return [EpisodeResult(tuple(returns[k].tolist()), int(kills[k]), bool(completed[k]),
                              int(steps[k]), int(work[k])) for k in range(n)]

    def _finish(self, team: Sequence[Member], tables: tuple[Any, Any, Any], seen: Any,
                learn: bool) -> None:
        """Hand the learned tables, or the greedy decisions' counts, to the learners."""
        q, visits, eps = tables
        if learn:
            _write_back(team, q, visits, eps)
        else:
            for k, m in enumerate(team):
                if m.learner is not None:
                    m.learner.tally(seen[k, :len(m.learner.q)].tolist())


def _pack(trees: Sequence[Tree | None]) -> tuple[Any, ...]:
    """Roots, spans and the concatenated arrays of every agent's lowered tree, + treed."""
    roots, spans = np.zeros(len(trees), np.int64), np.zeros((len(trees), 6), np.int64)
    nodes, values, code, consts = [np.zeros((0, 7), np.int64)], [np.zeros(0)], \
        [np.zeros((0, 2), np.int64)], [np.zeros(0)]
    depth = 1
    at = [0, 0, 0]
    for k, tree in enumerate(trees):
        if tree is None:
            spans[k] = [at[0], at[0], at[1], at[1], at[2], at[2]]
            continue
        flat = lower(tree)
        roots[k], depth = flat.root, max(depth, flat.stack)
        ends = [at[0] + len(flat.nodes), at[1] + len(flat.code), at[2] + len(flat.consts)]
        spans[k] = [at[0], ends[0], at[1], ends[1], at[2], ends[2]]
        at = ends
        nodes.append(flat.nodes)
        values.append(flat.values)
        code.append(flat.code)
        consts.append(flat.consts)
    treed = np.array([t is not None for t in trees], np.bool_)
    return (roots, spans, np.concatenate(nodes), np.concatenate(values),
            np.concatenate(code), np.concatenate(consts), np.zeros(depth + 1), treed)


def _tables(team: Sequence[Member], n_actions: int) -> tuple[Any, Any, Any]:
    """The learners' Q-values, visits and ε as ``[agent, leaf, action]`` arrays."""
    rows = max([1] + [len(m.learner.q) for m in team if m.learner is not None])
    q = np.zeros((len(team), rows, n_actions))
    visits = np.zeros((len(team), rows, n_actions), np.int64)
    eps = np.zeros((len(team), rows))
    for k, m in enumerate(team):
        if m.learner is not None:
            n = len(m.learner.q)
            q[k, :n], visits[k, :n] = m.learner.q, m.learner.visits
            eps[k, :n] = m.learner.eps
    return q, visits, eps


def _write_back(team: Sequence[Member], q: Any, visits: Any, eps: Any) -> None:
    """Copy the learned tables into each member's ``Learner`` (plain lists, as it holds)."""
    for k, m in enumerate(team):
        if m.learner is not None:
            n = len(m.learner.q)
            m.learner.q = q[k, :n].tolist()
            m.learner.visits = visits[k, :n].tolist()
            m.learner.eps = eps[k, :n].tolist()
