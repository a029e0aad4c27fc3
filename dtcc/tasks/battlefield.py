"""Multi-agent tasks: a PettingZoo parallel environment seen as one team learning.

A task names the environment and its arguments, the agents and their teams, which team
learns, and the names of the tree's inputs (after the feature stage) and of the actions.
Any parallel environment with ``Box`` observations and ``Discrete`` actions fits
(:func:`inspect_task` derives the spec from a live environment, the identity stage over its
flattened observation); Battlefield (thesis chapter 6) is registered with its 34-feature
stage, the 21 actions of Table 6.2 and the thesis' rewards.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np

from dtcc.errors import ConfigError
from dtcc.ir.program import InputSpec, Signature
from dtcc.tasks.battlefield_features import FEATURES
from dtcc.tasks.imports import check_import
from dtcc.validate import check_int

__all__ = ["ACTIONS", "BATTLEFIELD", "BATTLEFIELD_ENV", "MAX_CYCLES", "TASKS", "MultiAgentTask",
           "get_task", "inspect_task"]

ACTIONS: Final[tuple[tuple[str, str], ...]] = (
    ("m2a", "move 2 squares above"), ("m1al", "move 1 square above-left"),
    ("m1a", "move 1 square above"), ("m1ar", "move 1 square above-right"),
    ("m2l", "move 2 squares left"), ("m1l", "move 1 square left"), ("mn", "no action"),
    ("m1r", "move 1 square right"), ("m2r", "move 2 squares right"),
    ("m1bl", "move 1 square below-left"), ("m1b", "move 1 square below"),
    ("m1br", "move 1 square below-right"), ("m2b", "move 2 squares below"),
    ("a_al", "attack above-left"), ("a_a", "attack above"), ("a_ar", "attack above-right"),
    ("a_l", "attack left"), ("a_r", "attack right"), ("a_bl", "attack below-left"),
    ("a_b", "attack below"), ("a_br", "attack below-right"),
)
"""(abbreviation, Table 6.2 words) per magent2 action index 0..20."""

BATTLEFIELD_ENV: Final[Mapping[str, Any]] = {
    "map_size": 80, "minimap_mode": True, "step_reward": -0.005, "dead_penalty": -0.1,
    "attack_penalty": -0.1, "attack_opponent_reward": 0.9, "extra_features": False}
"""The thesis' environment arguments (magent2's defaults differ; max_cycles is the task's)."""


@dataclass(frozen=True)
class MultiAgentTask:
    """What a multi-agent run needs to know of its environment."""

    id: str
    entry: str
    """``module:function`` building the parallel environment (``**env, max_cycles=...``)."""
    team: tuple[str, ...]
    """The learning team's agents, in order: agent ``i`` of a team file is ``team[i]``."""
    opponents: tuple[str, ...]
    """The other team's agents (uniformly random actions)."""
    inputs: tuple[InputSpec, ...]
    actions: tuple[tuple[str, str], ...]
    features: str = "identity"
    """``battlefield`` (the 34 features of Table 6.1) or ``identity`` (flattened obs)."""
    obs_shape: tuple[int, ...] = ()
    env: Mapping[str, Any] = field(default_factory=dict)
    max_cycles: int = 500
    opponent_actions: int = 0
    """Actions of an opponent (0: the same as the team's)."""

    @property
    def n_actions(self) -> int:
        """Actions of every agent (one Discrete space)."""
        return len(self.actions)

    @property
    def n_foe_actions(self) -> int:
        """Actions an opponent draws from."""
        return self.opponent_actions or self.n_actions

    @property
    def n_raw(self) -> int:
        """Numbers in one raw observation."""
        return int(np.prod(self.obs_shape))

    @property
    def signature(self) -> Signature:
        """What the IR parser and type checker see."""
        return Signature(tuple(s.name for s in self.inputs), "discrete", self.n_actions)

    def make_env(self) -> Any:
        """A fresh parallel environment with the task's arguments."""
        module, _, name = self.entry.partition(":")
        factory: Callable[..., Any] = getattr(importlib.import_module(module), name)
        return factory(**self.env, max_cycles=self.max_cycles)


def _battlefield(max_cycles: int = 500) -> MultiAgentTask:
    inputs = tuple(InputSpec(name, label, "", 0.0, 1.0) for name, label in FEATURES)
    return MultiAgentTask(
        id="battlefield", entry="magent2.environments.battlefield_v5:parallel_env",
        team=tuple(f"blue_{i}" for i in range(12)), opponents=tuple(f"red_{i}" for i in range(12)),
        inputs=inputs, actions=ACTIONS, features="battlefield", obs_shape=(13, 13, 9),
        env=dict(BATTLEFIELD_ENV), max_cycles=max_cycles)


BATTLEFIELD: Final = _battlefield()
TASKS: Final[dict[str, Callable[[int], MultiAgentTask]]] = {"battlefield": _battlefield}


MAX_CYCLES: Final = 100_000
"""Steps of one episode at most (the thesis: 500). Its draws are held a chunk of steps at a
time (``dtcc.kinds.team.draws``), but the stream is drawn through to the time limit (36
numbers a step for 12 against 12) before the episode starts, so this bounds that time."""


def get_task(name: str, max_cycles: int = 500) -> MultiAgentTask:
    """A registered task, or a ``module:function`` entry point the user allowed to import."""
    check_int("max_cycles", max_cycles, low=1, high=MAX_CYCLES)
    if name in TASKS:
        return TASKS[name](max_cycles)
    if ":" in name:
        return inspect_task(name, max_cycles=max_cycles)
    raise ConfigError("task.env", f"unknown multi-agent task {name!r} (known: "
                      f"{', '.join(sorted(TASKS))}, or module:function of a PettingZoo "
                      "parallel environment)")


def inspect_task(entry: str, team: str = "", max_cycles: int = 500) -> MultiAgentTask:
    """The spec of any parallel environment with Box observations and Discrete actions.

    Teams are the agent-name prefixes before the last ``_``; the learning team is ``team``
    or the last prefix in name order, and every other agent is an opponent.
    """
    check_import(entry)  # it imports the module and calls the function: only if allowed
    task = MultiAgentTask(entry, entry, (), (), (), ())
    try:
        env = task.make_env()
    except (ImportError, AttributeError, ValueError, TypeError) as exc:
        raise ConfigError("task.env", f"cannot build {entry!r} ({exc})") from None
    agents = list(env.possible_agents)
    prefixes = sorted({a.rpartition("_")[0] or a for a in agents})
    chosen = team or prefixes[-1]
    mine = tuple(a for a in agents if (a.rpartition("_")[0] or a) == chosen)
    others = tuple(a for a in agents if a not in mine)
    space, acts = env.observation_space(mine[0]), env.action_space(mine[0])
    foe = env.action_space(others[0]) if others else acts
    if not hasattr(space, "shape") or not hasattr(acts, "n") or not hasattr(foe, "n"):
        raise ConfigError("task.env", f"{entry}: needs Box observations and Discrete actions")
    shape = tuple(int(s) for s in space.shape)
    n = int(np.prod(shape))
    low = np.broadcast_to(space.low, shape).ravel()
    high = np.broadcast_to(space.high, shape).ravel()
    inputs = tuple(InputSpec(f"o{i}", f"observation {i}", "", float(low[i]), float(high[i]))
                   for i in range(n))
    env.close()
    return MultiAgentTask(entry, entry, mine, others, inputs,
                          tuple((f"a{k}", f"action {k}") for k in range(int(acts.n))),
                          "identity", shape, {}, max_cycles, int(foe.n))
