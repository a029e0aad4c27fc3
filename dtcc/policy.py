"""The ``*.policy.json`` artefact (format ``dtcc.policy/1``): an evolved policy, portable.

A policy file is the hand-off between evolving and deploying: it holds the task's inputs and
outputs, the tree with its leaves resolved to actions, what Q-learning left in each leaf,
the scores, and where it all came from. Loading checks every field and the consistency
between them (an edited tree whose leaf table no longer matches is refused) and never
evaluates or unpickles anything.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from dtcc.artifacts import write_json
from dtcc.errors import DtccError, PolicyError
from dtcc.ir.jsonio import from_json, to_json
from dtcc.ir.nodes import Action, Leaf
from dtcc.ir.program import FEATURE_KINDS, OUTPUT_KINDS, Features, InputSpec, Outputs, Program
from dtcc.ir.typecheck import typecheck
from dtcc.ir.walk import depth, leaves, splits

__all__ = ["FORMAT", "LeafStats", "Policy", "load", "loads"]

FORMAT = "dtcc.policy/1"

_METRIC_KEYS = (
    "train_mean", "test_mean", "test_std", "test_episodes", "solved", "solved_share",
    "complexity_M", "depth", "splits", "leaves",
)
_PROVENANCE_KEYS = (
    "dtcc_version", "grammar", "grammar_sha256", "phenotype", "genotype", "seed",
    "generation", "passes", "command",
)


@dataclass(frozen=True)
class LeafStats:
    """What Q-learning left in one leaf: its greedy action, action values and visit counts."""

    action: int | None = None
    q: tuple[float, ...] = ()
    visits: tuple[int, ...] = ()
    coverage: float | None = None


@dataclass(frozen=True)
class Policy:
    """An evolved policy: the program plus learned leaf data, scores and provenance."""

    program: Program
    leaves: dict[int, LeafStats] = field(default_factory=dict)
    metrics: dict[str, Any] = field(default_factory=dict)
    provenance: dict[str, Any] = field(default_factory=dict)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the policy atomically as ``dtcc.policy/1`` JSON."""
        return write_json(path, self.to_json())

    def to_json(self) -> dict[str, Any]:
        """The policy as plain JSON data."""
        return {
            "format": FORMAT,
            "task": _task_to_json(self.program),
            "tree": to_json(self.program.tree),
            "leaves": {str(k): _leaf_to_json(v) for k, v in sorted(self.leaves.items())},
            "metrics": dict(self.metrics),
            "provenance": dict(self.provenance),
        }

    def with_tree(self, program: Program, **provenance: Any) -> Policy:
        """A copy with a rewritten program whose structural metrics are recomputed."""
        kept = {leaf.id: self.leaves.get(leaf.id, LeafStats()) for leaf in leaves(program.tree)}
        metrics = {**self.metrics, **_structure(program)}
        return replace(self, program=program, leaves=kept, metrics=metrics,
                       provenance={**self.provenance, **provenance})


def _structure(program: Program) -> dict[str, Any]:
    from dtcc.metrics import complexity

    tree = program.tree
    return {"complexity_M": complexity(tree), "depth": depth(tree),
            "splits": len(splits(tree)), "leaves": len(leaves(tree))}


def _bound(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _task_to_json(program: Program) -> dict[str, Any]:
    out = program.outputs
    return {
        "kind": program.task_kind,
        "id": program.task_id,
        "inputs": [
            {"name": i.name, "label": i.label, "unit": i.unit,
             "low": _bound(i.low), "high": _bound(i.high)}
            for i in program.inputs
        ],
        "features": program.features.kind,
        "outputs": {"kind": out.kind, "names": list(out.names),
                    "table": [list(row) for row in out.table], "units": list(out.units)},
    }


def _leaf_to_json(stats: LeafStats) -> dict[str, Any]:
    data: dict[str, Any] = {"action": stats.action, "q": list(stats.q),
                            "visits": list(stats.visits)}
    if stats.coverage is not None:
        data["coverage"] = stats.coverage
    return data


# --- loading --------------------------------------------------------------------------------


class _Reader:
    """Typed access to a JSON object that reports the dotted path of whatever is wrong."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, what: str) -> PolicyError:
        return PolicyError(f"{self.source}: {where}", what)

    def obj(self, value: Any, where: str, keys: tuple[str, ...] = (),
            required: tuple[str, ...] = ()) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(where, f"expected an object, got {type(value).__name__}")
        unknown = sorted(set(value) - set(keys)) if keys else []
        if unknown:
            raise self.fail(where, f"unknown key {unknown[0]!r}")
        for key in required:
            if key not in value:
                raise self.fail(where, f"missing key {key!r}")
        return value

    def string(self, value: Any, where: str) -> str:
        if not isinstance(value, str):
            raise self.fail(where, f"expected a string, got {type(value).__name__}")
        return value

    def number(self, value: Any, where: str, default: float) -> float:
        if value is None:
            return default
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(where, f"expected a number or null, got {type(value).__name__}")
        return float(value)

    def strings(self, value: Any, where: str) -> tuple[str, ...]:
        if not isinstance(value, list):
            raise self.fail(where, "expected a list of strings")
        return tuple(self.string(v, f"{where}[{i}]") for i, v in enumerate(value))


def _read_inputs(r: _Reader, value: Any) -> tuple[InputSpec, ...]:
    if not isinstance(value, list) or not value:
        raise r.fail("task.inputs", "expected a non-empty list")
    specs = []
    for i, item in enumerate(value):
        where = f"task.inputs[{i}]"
        d = r.obj(item, where, ("name", "label", "unit", "low", "high"), ("name",))
        name = r.string(d["name"], f"{where}.name")
        if not name.isidentifier():
            raise r.fail(f"{where}.name", f"{name!r} is not an identifier")
        specs.append(InputSpec(
            name=name, label=r.string(d.get("label", ""), f"{where}.label"),
            unit=r.string(d.get("unit", ""), f"{where}.unit"),
            low=r.number(d.get("low"), f"{where}.low", -math.inf),
            high=r.number(d.get("high"), f"{where}.high", math.inf)))
    return tuple(specs)


def _read_outputs(r: _Reader, value: Any) -> Outputs:
    d = r.obj(value, "task.outputs", ("kind", "names", "table", "units"), ("kind",))
    kind = d["kind"]
    if kind not in OUTPUT_KINDS:
        raise r.fail("task.outputs.kind", f"unknown output kind {kind!r}")
    table = d.get("table", [])
    if not isinstance(table, list) or not all(
        isinstance(row, list) and all(isinstance(v, int | float) and not isinstance(v, bool)
                                      for v in row) for row in table):
        raise r.fail("task.outputs.table", "expected a list of lists of numbers")
    return Outputs(kind=kind, names=r.strings(d.get("names", []), "task.outputs.names"),
                   table=tuple(tuple(float(v) for v in row) for row in table),
                   units=r.strings(d.get("units", []), "task.outputs.units"))


def _read_program(r: _Reader, doc: dict[str, Any]) -> Program:
    task = r.obj(doc["task"], "task", ("kind", "id", "inputs", "features", "outputs"),
                 ("inputs", "outputs"))
    features = r.string(task.get("features", "identity"), "task.features")
    if features not in FEATURE_KINDS:
        raise r.fail("task.features", f"unknown feature stage {features!r}")
    try:
        tree = from_json(doc["tree"])
    except DtccError as exc:  # its where is the JSON path inside the tree
        raise r.fail(exc.where, exc.what) from exc
    program = Program(inputs=_read_inputs(r, task["inputs"]), tree=tree,
                      outputs=_read_outputs(r, task["outputs"]), features=Features(features),
                      task_id=r.string(task.get("id", ""), "task.id"),
                      task_kind=r.string(task.get("kind", "gymnasium"), "task.kind"))
    try:
        typecheck(tree, program.signature)
    except DtccError as exc:
        raise r.fail(exc.where, exc.what) from exc
    return program


def _read_leaves(r: _Reader, value: Any, program: Program) -> dict[int, LeafStats]:
    table = r.obj(value, "leaves")
    tree_leaves = {leaf.id: leaf for leaf in leaves(program.tree)}
    if set(table) != {str(k) for k in tree_leaves}:
        raise r.fail("leaves", f"leaf ids {sorted(table)} do not match the tree's "
                               f"{sorted(tree_leaves)}")
    found: dict[int, LeafStats] = {}
    for key, item in table.items():
        where = f"leaves.{key}"
        d = r.obj(item, where, ("action", "q", "visits", "coverage"))
        stats = LeafStats(
            action=d.get("action"),
            q=tuple(r.number(v, f"{where}.q", math.nan) for v in d.get("q", [])),
            visits=tuple(int(r.number(v, f"{where}.visits", 0)) for v in d.get("visits", [])),
            coverage=None if d.get("coverage") is None
            else r.number(d["coverage"], f"{where}.coverage", 0.0))
        _check_leaf(r, where, stats, tree_leaves[int(key)])
        found[int(key)] = stats
    return found


def _check_leaf(r: _Reader, where: str, stats: LeafStats, leaf: Leaf) -> None:
    if isinstance(leaf.output, Action) and stats.action not in (None, leaf.output.k):
        raise r.fail(f"{where}.action", f"says {stats.action} but the tree's leaf {leaf.id} "
                                        f"is action({leaf.output.k})")
    if stats.visits and len(stats.visits) != len(stats.q):
        raise r.fail(f"{where}.visits", "must have one count per Q-value")


def _check_metrics(r: _Reader, metrics: dict[str, Any], program: Program) -> None:
    for key, value in _structure(program).items():
        if key in metrics and key != "complexity_M" and metrics[key] != value:
            raise r.fail(f"metrics.{key}", f"says {metrics[key]} but the tree has {value}")


def loads(text: str, source: str = "<policy>") -> Policy:
    """Parse and validate a policy document; raises ``PolicyError`` with one clear line."""
    r = _Reader(source)
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise r.fail(f"{exc.lineno}:{exc.colno}", f"not valid JSON ({exc.msg})") from exc
    doc = r.obj(doc, "document", ("format", "task", "tree", "leaves", "metrics", "provenance"),
                ("format", "task", "tree"))
    if doc["format"] != FORMAT:
        raise r.fail("format", f"expected {FORMAT!r}, got {doc['format']!r}")
    program = _read_program(r, doc)
    metrics = r.obj(doc.get("metrics", {}), "metrics", _METRIC_KEYS)
    _check_metrics(r, metrics, program)
    provenance = r.obj(doc.get("provenance", {}), "provenance", _PROVENANCE_KEYS)
    leaf_table = _read_leaves(r, doc.get("leaves", {}), program) if "leaves" in doc else {}
    return Policy(program=program, leaves=leaf_table, metrics=dict(metrics),
                  provenance=dict(provenance))


def load(path: str | os.PathLike[str]) -> Policy:
    """Read and validate a ``*.policy.json`` file."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise PolicyError(str(path), f"cannot read ({exc.strerror})") from exc
    except UnicodeDecodeError as exc:
        raise PolicyError(str(path), "not a UTF-8 text file") from exc
    return loads(text, str(path))
