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

from dtcc import policy_schema as schema
from dtcc.artifacts import write_json
from dtcc.errors import DtccError, PolicyError
from dtcc.ir.features import STAGES, stage_for
from dtcc.ir.jsonio import from_json, to_json
from dtcc.ir.nodes import Action, Leaf, Slot
from dtcc.ir.program import Features, InputSpec, Outputs, Program
from dtcc.ir.text import output_text
from dtcc.ir.typecheck import typecheck
from dtcc.ir.walk import depth, leaves, splits

__all__ = ["FORMAT", "LeafStats", "Policy", "load", "loads"]

FORMAT = schema.FORMAT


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
    stage: dict[str, Any] | None = None
    """The parameters of a parameterised feature stage that reads the raw observation (a
    vision pipeline's kernels: ``{"kind": "vision", ...}``), checked by the registered
    stage of that kind; None for the policies whose ``task.features`` stage says it all."""

    @property
    def stage_kind(self) -> str:
        """The registered feature stage between the raw observation and the tree."""
        return str(self.stage["kind"]) if self.stage is not None else self.program.features.kind

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the policy atomically as ``dtcc.policy/1`` JSON.

        The document is validated exactly as ``load`` will read it, first: a file that
        ``load`` would refuse (a NaN score, an action out of range) is never written.

        Raises:
            PolicyError: the policy is not a valid document (the field is named).
        """
        doc = self.to_json()
        loads(json.dumps(doc), f"{os.fspath(path)} (not written)")
        return write_json(path, doc)

    def to_json(self) -> dict[str, Any]:
        """The policy as plain JSON data."""
        return {
            "format": FORMAT,
            "task": _task_to_json(self.program),
            "tree": to_json(self.program.tree),
            "leaves": {str(k): _leaf_to_json(v) for k, v in sorted(self.leaves.items())},
            "metrics": dict(self.metrics),
            "provenance": dict(self.provenance),
            **({"stage": self.stage} if self.stage is not None else {}),
        }

    def leaf_actions(self) -> dict[int, int]:
        """The action (or slot) each leaf's table records: what a ``Learned()`` leaf does."""
        return {k: s.action for k, s in self.leaves.items() if s.action is not None}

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
# Types, ranges and finiteness of every field are ``dtcc.policy_schema``'s, checked before
# anything below runs; this half only builds objects and checks fields against each other.


def _fail(source: str, where: str, what: str) -> PolicyError:
    return PolicyError(f"{source}: {where}", what)


def _float(value: float | None, default: float) -> float:
    return default if value is None else float(value)


def _read_inputs(source: str, items: list[dict[str, Any]]) -> tuple[InputSpec, ...]:
    specs: list[InputSpec] = []
    seen: dict[str, int] = {}
    for i, d in enumerate(items):
        where, name = f"task.inputs[{i}]", d["name"]
        if name in seen:  # the emitted code would assign it twice and read the later value
            raise _fail(source, f"{where}.name", f"{name!r} is already the name of input "
                                                 f"{seen[name]}; input names must be unique")
        seen[name] = i
        low, high = _float(d.get("low"), -math.inf), _float(d.get("high"), math.inf)
        if low > high:
            raise _fail(source, where, f"low {low!r} > high {high!r}")
        specs.append(InputSpec(name=name, label=d.get("label", ""), unit=d.get("unit", ""),
                               low=low, high=high))
    return tuple(specs)


def _read_outputs(source: str, d: dict[str, Any]) -> Outputs:
    table = tuple(tuple(float(v) for v in row) for row in d.get("table", []))
    names = tuple(d.get("names", []))
    widths = {len(row) for row in table}
    if len(widths) > 1:
        raise _fail(source, "task.outputs.table", "rows differ in length")
    if d["kind"] == "continuous" and names and widths and widths != {len(names)}:
        raise _fail(source, "task.outputs.table", f"rows have {widths.pop()} components but "
                                                  f"task.outputs.names names {len(names)}")
    return Outputs(kind=d["kind"], names=names, table=table, units=tuple(d.get("units", [])))


def _read_program(source: str, doc: dict[str, Any]) -> Program:
    task = doc["task"]
    try:
        tree = from_json(doc["tree"])
    except DtccError as exc:  # its where is the JSON path inside the tree
        raise _fail(source, exc.where, exc.what) from exc
    program = Program(inputs=_read_inputs(source, task["inputs"]), tree=tree,
                      outputs=_read_outputs(source, task["outputs"]),
                      features=Features(task.get("features", "identity")),
                      task_id=task.get("id", ""), task_kind=task.get("kind", "gymnasium"))
    try:
        typecheck(tree, program.signature)
        # Registered stages only, checked on these inputs (min-max needs finite bounds); a
        # parameterised stage (``stage``) is checked with its parameters, below.
        if doc.get("stage") is None:
            if program.features.kind not in STAGES:
                import dtcc.tasks.stages  # noqa: F401  # the task stages, registered
            stage_for(program.features.kind, program.inputs)
    except DtccError as exc:
        raise _fail(source, exc.where, exc.what) from exc
    _check_known_task(source, program)
    return program


def _check_known_task(source: str, program: Program) -> None:
    """A policy naming a built-in gymnasium task must read that task's observation."""
    if program.task_kind != "gymnasium":
        return
    from dtcc.tasks.spec import BUILTIN_TASKS  # imports gymnasium: only when it matters

    spec = BUILTIN_TASKS.get(program.task_id)
    if spec is None:
        return
    if len(program.inputs) != spec.n_inputs:
        raise _fail(source, "task.inputs", f"declares {len(program.inputs)} inputs but "
                                           f"{spec.id} observes {spec.n_inputs}")
    names = program.outputs.names
    if program.outputs.kind == spec.output_kind == "discrete" and len(names) != spec.n_actions:
        raise _fail(source, "task.outputs.names", f"names {len(names)} actions but {spec.id} "
                                                  f"has {spec.n_actions}")


def _read_leaves(source: str, table: dict[str, Any], program: Program) -> dict[int, LeafStats]:
    tree_leaves = {leaf.id: leaf for leaf in leaves(program.tree)}
    if len(tree_leaves) != len(leaves(program.tree)):
        raise _fail(source, "tree", "two leaves have the same id")
    if not table:  # no leaf data at all, as ``Policy(program).save()`` writes
        return {}
    if set(table) != {str(k) for k in tree_leaves}:
        raise _fail(source, "leaves", f"leaf ids {sorted(table, key=int)} do not match the "
                                      f"tree's {sorted(tree_leaves)}")
    found: dict[int, LeafStats] = {}
    for key, d in table.items():
        coverage = d.get("coverage")
        stats = LeafStats(action=d.get("action"), q=tuple(float(v) for v in d.get("q", [])),
                          visits=tuple(d.get("visits", [])),
                          coverage=None if coverage is None else float(coverage))
        _check_leaf(source, f"leaves.{key}", stats, tree_leaves[int(key)], program.outputs)
        found[int(key)] = stats
    return found


def _check_leaf(source: str, where: str, stats: LeafStats, leaf: Leaf, outputs: Outputs) -> None:
    fixed = leaf.output.k if isinstance(leaf.output, Action | Slot) else None
    if fixed is not None and stats.action not in (None, fixed):
        raise _fail(source, f"{where}.action", f"says {stats.action} but the tree's leaf "
                                               f"{leaf.id} is {output_text(leaf.output)}")
    count = outputs.count
    if stats.action is not None and stats.action >= count:
        raise _fail(source, f"{where}.action", f"{stats.action} is out of range (the policy "
                                               f"has {count} {outputs.kind} outputs)")
    if stats.q and count and len(stats.q) != count:
        raise _fail(source, f"{where}.q", f"has {len(stats.q)} values for {count} outputs")
    if stats.visits and len(stats.visits) != len(stats.q):
        raise _fail(source, f"{where}.visits", "must have one count per Q-value")


def _check_metrics(source: str, metrics: dict[str, Any], program: Program) -> None:
    for key, value in _structure(program).items():
        if metrics.get(key) is not None and key != "complexity_M" and metrics[key] != value:
            raise _fail(source, f"metrics.{key}", f"says {metrics[key]} but the tree has {value}")


def loads(text: str, source: str = "<policy>") -> Policy:
    """Parse and validate a policy document; raises only ``PolicyError``, with one clear line.

    ``dtcc.policy_schema`` checks every field's type and range first; then the tree is read,
    type-checked against the declared inputs and outputs, and the leaf table, metrics and
    a known task's observation size are checked against it.
    """
    doc = schema.check(schema.parse(text, source), source)
    program = _read_program(source, doc)
    metrics = doc.get("metrics", {})
    _check_metrics(source, metrics, program)
    leaf_table = _read_leaves(source, doc.get("leaves", {}), program)
    stage = doc.get("stage")
    if stage is not None:
        _check_stage(source, stage, program)
    return Policy(program=program, leaves=leaf_table, metrics=dict(metrics),
                  provenance=dict(doc.get("provenance", {})), stage=stage)


def _check_stage(source: str, stage: dict[str, Any], program: Program) -> None:
    """The registered stage of ``stage["kind"]`` checks its parameters against the inputs."""
    import dtcc.tasks.stages  # noqa: F401  # registers the task stages (vision, battlefield)

    if program.features.kind != "identity":
        raise _fail(source, "task.features", f"must be identity under a {stage['kind']} stage "
                                             f"(the tree reads the stage's outputs)")
    try:
        stage_for(str(stage["kind"]), program.inputs, stage)
    except DtccError as exc:
        raise _fail(source, exc.where, exc.what) from exc


def load(path: str | os.PathLike[str]) -> Policy:
    """Read and validate a ``*.policy.json`` file."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise PolicyError(str(path), f"cannot read ({exc.strerror or exc})") from exc
    except UnicodeDecodeError as exc:
        raise PolicyError(str(path), "not a UTF-8 text file") from exc
    return loads(text, str(path))
