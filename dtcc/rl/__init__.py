"""Q-learning leaves, episode loops, fitness (thesis Algorithm 3) and tree compilation."""

from dtcc.rl.backend import (
    BACKENDS,
    evaluate_greedy,
    make_evaluator,
    resolve_backend,
    train,
    warm_up,
)
from dtcc.rl.closure import TreeFunction, clear_cache, closure_source, compile_tree
from dtcc.rl.episodes import episode_seeds, generator, seed_sequence
from dtcc.rl.fitness import (
    INVALID_FITNESS,
    ActionTable,
    EarlyStopping,
    Evaluator,
    TestResult,
    TrainResult,
    resolve_leaves,
)
from dtcc.rl.qlearning import LeafTables, QParams, epsilon_at, greedy, select, update

__all__ = [
    "BACKENDS",
    "INVALID_FITNESS",
    "ActionTable",
    "EarlyStopping",
    "Evaluator",
    "LeafTables",
    "QParams",
    "TestResult",
    "TrainResult",
    "TreeFunction",
    "clear_cache",
    "closure_source",
    "compile_tree",
    "episode_seeds",
    "epsilon_at",
    "evaluate_greedy",
    "generator",
    "greedy",
    "make_evaluator",
    "resolve_backend",
    "resolve_leaves",
    "seed_sequence",
    "select",
    "train",
    "update",
    "warm_up",
]
