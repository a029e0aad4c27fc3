"""Issue 10 item 12: random mutations of valid policy files never crash a reader.

A mutation picks any JSON node of a valid document (the real CartPole policy, a continuous
one with learned leaves, a tabular one) and replaces it by another kind of value, a huge
integer, NaN/1e999 written as raw JSON text, a lone surrogate, or deletes or duplicates
it. ``dtcc.policy.loads`` must then return a policy or raise ``PolicyError`` (many
examples, in process); ``dtcc compile/test/simplify/inspect`` must exit 0 or 2 with one
``dtcc: error:`` line and never a traceback (a few examples, in subprocesses).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dtcc.errors import DtccError, PolicyError
from dtcc.policy import loads
from tests.policy.helpers import cartpole_doc, dtcc, iris_policy, learned_cartpole


def _short_genotype(doc: dict[str, Any]) -> dict[str, Any]:
    """The genotype's 1 000 codons would draw most mutations; five are as good a target."""
    doc["provenance"]["genotype"] = doc["provenance"]["genotype"][:5]
    return doc


SEEDS: list[dict[str, Any]] = [_short_genotype(cartpole_doc()), learned_cartpole().to_json(),
                               iris_policy().to_json()]

# Placeholders become raw JSON text after json.dumps: what Python's json cannot write.
_RAW = {"@NAN@": "NaN", "@INF@": "1e999", "@NEGINF@": "-Infinity", "@BIG@": "9" * 400,
        "@HUGE@": "9" * 5000, "@SURROGATE@": '"\\ud800"'}

REPLACEMENTS = st.one_of(
    st.sampled_from([None, True, False, 0, -1, 1, 2, 5, 2**63, -(2**70), 0.5, -0.0, 1e308,
                     "", "abc", "x", "CartPole-v1", "discrete", "minmax", "\x00", [], {},
                     [1, 2], ["a"], {"const": 1.0}, {"leaf": 0, "output": {"learned": None}},
                     *_RAW]),
    st.integers(), st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=5),
    st.lists(st.integers(-3, 3), max_size=3),
)


def _paths(doc: Any) -> list[tuple[Any, ...]]:
    """Every JSON path (keys and indices) in ``doc``, iteratively."""
    found: list[tuple[Any, ...]] = []
    stack: list[tuple[Any, tuple[Any, ...]]] = [(doc, ())]
    while stack:
        node, path = stack.pop()
        found.append(path)
        items = node.items() if isinstance(node, dict) else (
            enumerate(node) if isinstance(node, list) else ())
        stack.extend((child, (*path, key)) for key, child in items)
    return found


@st.composite
def mutated(draw: st.DrawFn) -> str:
    """A valid document with one to three random mutations, as JSON text."""
    doc = copy.deepcopy(draw(st.sampled_from(SEEDS)))
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(doc) if p]
        if not paths:
            break
        path = draw(st.sampled_from(sorted(paths, key=repr)))
        parent = doc
        for key in path[:-1]:
            parent = parent[key]
        key = path[-1]
        action = draw(st.sampled_from(["replace", "replace", "delete", "duplicate"]))
        if action == "delete":
            del parent[key]
        elif action == "duplicate" and isinstance(parent, list):
            parent.insert(key, copy.deepcopy(parent[key]))
        elif action == "duplicate":  # an object: copy the value under another key
            parent[draw(st.sampled_from(sorted(parent, key=repr)))] = copy.deepcopy(parent[key])
        else:
            # A copy: sampled_from hands out the same [] and {} objects every time, and a
            # later mutation inside one would change what the next examples draw.
            parent[key] = copy.deepcopy(draw(REPLACEMENTS))
    text = json.dumps(doc)
    for mark, raw in _RAW.items():
        text = text.replace(f'"{mark}"', raw)
    return text


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_loader_raises_only_policy_errors(text: str) -> None:
    try:
        loads(text, "p.json")
    except PolicyError as exc:
        assert "\n" not in str(exc), str(exc)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_what_loads_can_be_simplified_by_proof_and_rendered(text: str) -> None:
    """Past the loader: the proven passes and every emitter see only clean data."""
    from dtcc.emit import render
    from dtcc.kinds.tabular.simplify import simplify_table

    try:
        policy = loads(text, "p.json")
    except PolicyError:
        return
    for target in ("python", "c", "markdown"):
        try:
            render(policy, target, "policy")
        except DtccError:
            pass
    try:
        simplify_table(policy)
    except DtccError:
        pass


COMMANDS = [("inspect",), ("compile", "--target", "markdown", "--out-dir", "{dir}"),
            ("compile", "--target", "c", "--out-dir", "{dir}"),
            ("test", "--episodes", "1"), ("simplify", "--episodes", "1", "--proof-only",
                                          "-o", "{dir}/s.policy.json")]


@pytest.mark.e2e
@settings(max_examples=4, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(text=mutated(), command=st.sampled_from(COMMANDS))
def test_cli_never_shows_a_traceback(text: str, command: tuple[str, ...],
                                     tmp_path: Path) -> None:
    path = tmp_path / "m.policy.json"
    path.write_text(text, encoding="utf-8")
    args = [a.format(dir=tmp_path / "out") for a in command]
    result = dtcc(args[0], str(path), *args[1:])
    assert "Traceback" not in result.stderr, result.stderr
    assert result.returncode in (0, 2), result.stderr
    if result.returncode == 2:
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("dtcc: error: "), result.stderr
