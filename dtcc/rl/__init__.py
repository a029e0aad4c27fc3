"""Q-learning leaves, episode loops, fitness (thesis Algorithm 3) and tree compilation."""

from dtcc.rl.closure import TreeFunction, clear_cache, closure_source, compile_tree
from dtcc.rl.episodes import episode_seeds, generator, seed_sequence
from dtcc.rl.fitness import (
    INVALID_FITNESS,
    ActionTable,
    EarlyStopping,
    Evaluator,
    TestResult,
    TrainResult,
    evaluate_greedy,
    resolve_leaves,
    train,
)
from dtcc.rl.qlearning import LeafTables, QParams, epsilon_at, greedy, select, update

__all__ = [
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
    "resolve_leaves",
    "seed_sequence",
    "select",
    "train",
    "update",
]
