"""After the search: test the best tree, write its policy file and the run's figure.

The test uses greedy leaves with learning off, on episode seeds from a stream no training
episode ever drew from (``SeedSequence(seed, spawn_key=(2,))``), as the thesis' 100-episode
test does. A co-evolved (continuous) best pair becomes a policy whose leaves are
``Slot(k)`` and whose outputs carry the pair's action table; its run also gets
``actions.png``, the action values per generation from the checkpoint's UMDA history.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dtcc import __version__
from dtcc.artifacts import write_text
from dtcc.config import RunConfig
from dtcc.emit import render
from dtcc.grammar import Grammar
from dtcc.ir import parse
from dtcc.ir.program import Features, Outputs, Program
from dtcc.ir.walk import depth, leaves, splits
from dtcc.kinds.episodic import Best
from dtcc.metrics import complexity
from dtcc.passes.simplify import Simplified, simplify
from dtcc.plots import actions_plot, fitness_plot
from dtcc.policy import LeafStats, Policy
from dtcc.provenance import portable_command, portable_path
from dtcc.resources import grammar_path
from dtcc.rl import TestResult, greedy, resolve_leaves
from dtcc.rl.scoring import test_policy
from dtcc.run import LogRows, RunDir
from dtcc.tasks import TaskSpec, program_inputs

__all__ = ["FinishedRun", "best_policy", "finish"]


@dataclass(frozen=True)
class FinishedRun:
    """The tested best policy of a run."""

    policy: Policy
    test: TestResult
    simplified: Simplified
    outputs: tuple[Path, ...]


def best_policy(config: RunConfig, task: TaskSpec, grammar: Grammar, best: Best,
                test: TestResult | None, command: str) -> Policy:
    """The best individual as a ``dtcc.policy/1`` document (leaves resolved to actions)."""
    features = Features(config.task.features)
    tree = parse(best.phenotype, task.signature)
    actions = {i: greedy(list(row)) for i, row in enumerate(best.q)}
    continuous = task.output_kind == "continuous"
    resolved = resolve_leaves(tree, actions, slots=continuous)
    outputs = (Outputs("continuous", task.actions, best.actions, task.action_units)
               if continuous else Outputs("discrete", task.actions))
    program = Program(inputs=program_inputs(task, features), tree=resolved, outputs=outputs,
                      features=features, task_id=task.id, task_kind=task.kind)
    visits = test.leaf_visits if test else {}
    total = sum(visits.values()) or 1
    table = {leaf.id: LeafStats(action=int(getattr(leaf.output, "k", 0)),
                                q=best.q[leaf.id] if leaf.id < len(best.q) else (),
                                visits=best.visits[leaf.id] if leaf.id < len(best.visits) else (),
                                coverage=visits.get(leaf.id, 0) / total if test else None)
             for leaf in leaves(resolved)}
    return Policy(program=program, leaves=table,
                  metrics=_metrics(best, resolved, test),
                  provenance=_provenance(config, grammar, best, command))


def _metrics(best: Best, tree: Any, test: TestResult | None) -> dict[str, Any]:
    data: dict[str, Any] = {"train_mean": best.fitness}
    if test is not None:
        data.update(test_mean=test.mean, test_std=test.std, test_episodes=len(test.returns),
                    solved=test.solved, solved_share=test.solved_share)
    data.update(complexity_M=complexity(tree), depth=depth(tree), splits=len(splits(tree)),
                leaves=len(leaves(tree)))
    return data


def grammar_label(path: str | None) -> str:
    """How provenance names a grammar: a shipped one by its file name, others portably.

    Shipped grammars live wherever dtcc is installed, so their absolute path says nothing
    to a reviewer on another machine; another grammar is named relative to the current
    directory when beneath it, else by its file name (``dtcc.provenance.portable_path``):
    never by an absolute path of the writer's machine. The sha256 beside it pins the text.
    """
    if path is None:
        return "<string>"
    # Compared file to file: an installed package's grammars directory may be a
    # MultiplexedPath, whose str() is not a path at all.
    file = Path(path).resolve()
    shipped = grammar_path(file.name)
    return file.name if shipped.is_file() and shipped.resolve() == file else portable_path(path)


def _provenance(config: RunConfig, grammar: Grammar, best: Best, command: str) -> dict[str, Any]:
    return {"dtcc_version": __version__, "grammar": grammar_label(grammar.path),
            "grammar_sha256": grammar.sha256, "phenotype": best.phenotype,
            "genotype": best.genotype, "seed": config.run.seed, "generation": best.generation,
            "passes": [], "command": command or portable_command(sys.argv[1:])}


def _actions_figure(run_dir: RunDir, task: TaskSpec, title: str) -> None:
    """``actions.png`` from the UMDA history in the run's checkpoint (if it has one)."""
    try:
        checkpoint = json.loads(run_dir.checkpoint.read_text(encoding="utf-8"))
        history = checkpoint["state"]["umda"]["history"]
    except (OSError, KeyError, TypeError, json.JSONDecodeError):
        return
    if history:
        actions_plot(run_dir.actions_plot, [h["mean"] for h in history],
                     [h["std"] for h in history], task.actions,
                     f"{title}\nco-evolved action sets: population mean ± std per slot",
                     task.action_bounds, task.action_units)


def finish(config: RunConfig, run_dir: RunDir, task: TaskSpec, grammar: Grammar, best: Best,
           rows: LogRows, command: str = "") -> FinishedRun:
    """Test the best tree; write its policy, the figure, the simplified policy and its code.

    ``best.policy.json`` keeps the tree as evolved (with every leaf's Q-values);
    ``simplified.policy.json`` is what the passes left, and ``policy.py``, ``policy.h`` +
    ``policy.c`` and ``policy.md`` are compiled from it.
    """
    untested = best_policy(config, task, grammar, best, None, command)
    backend = config.fitness.backend  # the run's episodes, everywhere
    test = test_policy(untested, task, config.test.episodes, config.run.seed, config.test.noise,
                       backend)
    policy = best_policy(config, task, grammar, best, test, command)
    policy.save(run_dir.policy)
    title = f"{task.id} — {Path(str(grammar.path)).name}"
    fitness_plot(run_dir.plot, [r["generation"] for r in rows], [r["best"] for r in rows],
                 [r["mean"] for r in rows], title, threshold=task.solve_threshold)
    if task.output_kind == "continuous":
        _actions_figure(run_dir, task, title)
    simplified = simplify(policy, task, config.test.episodes, config.run.seed,
                          backend=backend)
    simplified.policy.save(run_dir.simplified)
    files = {name: text for target in ("python", "c", "markdown")
             for name, text in render(simplified.policy, target, "policy").items()}
    written = tuple(write_text(run_dir.path / name, text) for name, text in files.items())
    return FinishedRun(policy, test, simplified, written)
