"""Team runs (thesis chapter 6): co-evolution of one GE population per agent, or one tree.

Co-evolution: population ``k`` evolves agent ``k``; team ``i`` is the ``i``-th individual
of every population, so each individual is evaluated exactly once per generation, with
partners that change as selection shuffles the populations. After the evaluations, one
population drawn at random gives its fittest individual (parents and offspring) to every
other population, in place of a random offspring that keeps its parents (adoption, chapter
6.2.3); then every population applies the chapter-3 replacement. The single-population
baseline clones each tree to all agents (each with its own leaves) and scores it by the
mean of the agents' 70th percentiles.

Randomness, under ``SeedSequence(seed)``: ``(0, k, g)`` GE of population ``k`` in generation
``g``, ``(1, g, i)`` the episodes of team ``i``, ``(2,)`` the final test, ``(4, g)`` adoption.
Episodes run on ``[fitness] backend`` (PettingZoo's environment or the native engine):
the same numbers either way.
The checkpoint holds every population's state and the bests, so a resumed run ends
identical to an uninterrupted one, with any number of workers.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dtcc.ge import GrammaticalEvolution
from dtcc.grammar import Grammar, load
from dtcc.kinds.episodic import Mapped, Mapper
from dtcc.kinds.team.backend import factory, resolve_backend
from dtcc.kinds.team.best import AgentBest, read_bests
from dtcc.kinds.team.config import TeamConfig, dump_toml, fingerprint
from dtcc.kinds.team.evaluate import INVALID, TeamJob, TeamResult
from dtcc.kinds.workspace import resolve_grammar
from dtcc.run import Reporter, RunDir, RunOutcome, Saved, map_jobs
from dtcc.run.plan import Plan, run_plan
from dtcc.run.seeds import generator, sequence
from dtcc.tasks.battlefield import MultiAgentTask, get_task

__all__ = ["KIND", "TeamGenerations", "evolve_team", "team_grammar"]

KIND = "team"


def team_grammar(config: TeamConfig, task: MultiAgentTask) -> Grammar:
    """The run's grammar bound to the task's inputs and actions."""
    path = resolve_grammar(config.grammar.path, config.base_dir)
    return load(path, bindings={"n_inputs": len(task.inputs), "n_actions": task.n_actions})


@dataclass
class TeamGenerations:
    """Either mode's generation step over its GE populations (one for ``single``)."""

    config: TeamConfig
    seats: int
    mapper: Mapper
    pops: list[GrammaticalEvolution]
    best: list[AgentBest | None]
    per_generation: int = field(init=False)

    def __post_init__(self) -> None:
        self.per_generation = self.config.ge.n_p

    @property
    def single(self) -> bool:
        """One tree cloned to every agent (the baseline)."""
        return self.config.team.mode == "single"

    def done(self) -> int:
        """Generations told so far."""
        return self.pops[0].next_rng_index

    def step(self, executor: Executor, on_result: Callable[[int], None]) -> dict[str, Any]:
        """Ask every population, evaluate the teams, adopt, tell, keep the bests."""
        seed, index = self.config.run.seed, self.done()
        genos = [pop.asked(generator(seed, "search", k, index)) for k, pop in enumerate(self.pops)]
        mapped = [[_text(self.mapper(g)) for g in row] for row in genos]
        jobs = [TeamJob(self._team(mapped, i),
                        sequence(seed, "evaluation", index, i),
                        self.config.team.episodes) for i in range(self.config.ge.n_p)]
        results: list[TeamResult] = map_jobs(executor, jobs, on_result=on_result)
        fitness = self._fitness(results, mapped)
        self._remember(genos, mapped, results, fitness, index)
        if not self.single and self.config.team.adoption and index > 0:
            self._adopt(genos, fitness, generator(seed, "adoption", index))
        for pop, values in zip(self.pops, fitness, strict=True):
            pop.tell(values)
        return _row(fitness, results)

    def _team(self, mapped: list[list[str | None]], i: int) -> tuple[str | None, ...]:
        if self.single:
            return (mapped[0][i],) * self.seats
        return tuple(row[i] for row in mapped)

    def _fitness(self, results: list[TeamResult],
                 mapped: list[list[str | None]]) -> list[list[float]]:
        if self.single:
            return [[statistics.fmean(r.fitness) if m is not None else INVALID
                     for r, m in zip(results, mapped[0], strict=True)]]
        return [[r.fitness[k] for r in results] for k in range(self.seats)]

    def _remember(self, genos: list[list[Any]], mapped: list[list[str | None]],
                  results: list[TeamResult], fitness: list[list[float]], index: int) -> None:
        """Keep each seat's best (single: the best tree with all its agents' leaves)."""
        for k in range(self.seats):
            p = 0 if self.single else k
            for i, result in enumerate(results):
                text, leaves, value = mapped[p][i], result.leaves[k], fitness[p][i]
                held = self.best[k]
                if text is None or leaves is None or (held is not None and value <= held.fitness):
                    continue
                self.best[k] = AgentBest(value, [int(c) for c in genos[p][i]], text, index,
                                         leaves)

    def _adopt(self, genos: list[list[Any]], fitness: list[list[float]],
               rng: np.random.Generator) -> None:
        """Copy a random population's fittest into a random offspring slot of the others."""
        source = int(rng.integers(len(self.pops)))
        pop = self.pops[source]
        pool = [*zip(pop.population.tolist(), pop.fitness.tolist(), strict=True),
                *zip([g.tolist() for g in genos[source]], fitness[source], strict=True)]
        genotype, value = max(pool, key=lambda item: item[1])  # first among equals
        for k, other in enumerate(self.pops):
            slot = int(rng.integers(self.config.ge.n_p))
            if k == source:
                continue
            other.adopt(slot, genotype)
            fitness[k][slot] = value

    def state(self) -> dict[str, Any]:
        """Every population's state and each seat's best."""
        return {"pops": [pop.state() for pop in self.pops],
                "best": [None if b is None else b.to_json() for b in self.best]}

    def summary(self, row: dict[str, Any]) -> str:
        """Best and mean fitness, and the teams' mean kills."""
        return f"best {row['best']:.2f}  mean {row['mean']:.2f}  kills {row['kills_mean']:.2f}"


def _text(mapped: Mapped | None) -> str | None:
    """The phenotype text a job carries (workers parse and cache it)."""
    return None if mapped is None else mapped.phenotype


def _row(fitness: list[list[float]], results: Sequence[TeamResult]) -> dict[str, Any]:
    flat = [v for row in fitness for v in row]
    valid = [v for v in flat if v > INVALID]
    return {"best": max(flat), "mean": statistics.fmean(valid) if valid else INVALID,
            "valid_share": len(valid) / len(flat),
            "kills_mean": statistics.fmean(r.kills_mean for r in results),
            "kills_best": max(r.kills_mean for r in results),
            "evaluations": len(results), "agent_steps": sum(r.agent_steps for r in results)}


def _restore(config: TeamConfig, seats: int, mapper: Mapper, saved: Saved | None,
             where: str) -> TeamGenerations:
    n_pops = 1 if config.team.mode == "single" else seats
    if saved is None:
        return TeamGenerations(config, seats, mapper,
                               [GrammaticalEvolution(config.ge) for _ in range(n_pops)],
                               [None] * seats)
    pops = saved.state.get("pops")
    if not isinstance(pops, list) or len(pops) != n_pops:
        from dtcc.errors import DtccError
        raise DtccError(where, f"corrupted checkpoint (pops is not a list of {n_pops})")
    return TeamGenerations(config, seats, mapper,
                           [GrammaticalEvolution.from_state(config.ge, p) for p in pops],
                           read_bests(saved.state, seats, where))


def evolve_team(config: TeamConfig, run_dir: RunDir, *, resume: bool = False,
                force: bool = False, reporter: Reporter | None = None,
                clock: Callable[[], float] = time.monotonic) -> RunOutcome[list[AgentBest | None]]:
    """Run (or resume) a team evolution into ``run_dir``."""
    task = get_task(config.task.env, config.task.max_cycles)
    mapper = Mapper(team_grammar(config, task), config.grammar.max_wraps)
    seats, where = len(task.team), str(run_dir.checkpoint)
    plan = Plan(KIND, dump_toml(config), fingerprint(config), config.run.generations,
                config.run.workers, lambda saved: _restore(config, seats, mapper, saved, where),
                factory, (config.task.env, config.task.max_cycles, config.iql,
                          resolve_backend(config.fitness.backend, task)))
    return run_plan(plan, run_dir, resume=resume, force=force, reporter=reporter, clock=clock)
