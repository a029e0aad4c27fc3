"""The schema of a ``dtcc.policy/1`` document: every field's type, range and finiteness.

A policy file is user input like any other: hand-edited, truncated, or forged. Before this
module, each field was checked (or not) where it was read, so a number where a list was
expected, ``NaN`` in a visit count or a 400-digit constant reached ``int()``, ``float()`` or
an emitter and ended in a traceback or in a rule sheet saying "covers nan %". Now the whole
document is checked here, once, against ``DOCUMENT`` below, before any object is built:

- ``parse`` turns text into JSON data and raises nothing but ``PolicyError`` (``NaN`` and
  ``Infinity`` tokens, integers longer than Python converts, nesting deeper than the JSON
  reader recurses);
- ``check`` walks the data against the schema; what passes converts with ``float``/``int``
  without overflow, every number is finite and in its range, every string is encodable.

Consistency *between* fields (leaf ids against the tree, actions against the outputs,
inputs against a known task) is ``dtcc.policy``'s job; the tree's node shapes are
``dtcc.ir.jsonio``'s, which only ever sees a tree whose numbers and strings passed here.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Final

from dtcc.errors import PolicyError
from dtcc.validate import check_int, check_number

__all__ = ["DOCUMENT", "FORMAT", "StageData", "check", "parse"]

FORMAT: Final = "dtcc.policy/1"

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_LEAF_KEY = re.compile(r"0|[1-9][0-9]{0,17}")


def _kind(value: object) -> str:
    """A JSON value's kind in words, for error lines (never the value, which may be huge)."""
    names = {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
             int: "an integer", float: "a number", type(None): "null"}
    return names.get(type(value), type(value).__name__)


def _fail(where: str, what: str) -> PolicyError:
    return PolicyError(where, what)


def _check_text(value: str, where: str) -> None:
    r"""A string must be valid Unicode: a lone surrogate (``"\ud800"``) cannot be written."""
    try:
        value.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise _fail(where, f"not valid Unicode (lone surrogate at character {exc.start})") \
            from None


# --- the field types ----------------------------------------------------------------------


class Field:
    """One node of the schema: ``check`` raises ``PolicyError`` at ``where`` or returns."""

    null: bool = False

    def check(self, value: Any, where: str) -> None:
        """Refuse ``value`` unless it has this field's type and range."""
        raise NotImplementedError

    def __call__(self, value: Any, where: str) -> None:
        if value is None and self.null:
            return
        self.check(value, where)


@dataclass(frozen=True)
class Number(Field):
    """A finite number (an integer is a number; a boolean is not) in ``[low, high]``."""

    low: float | None = None
    high: float | None = None
    null: bool = False

    def check(self, value: Any, where: str) -> None:
        """Finite and in range."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise _fail(where, f"expected a number{' or null' * self.null}, got {_kind(value)}")
        check_number(where, value, self.low, self.high, error=PolicyError)


@dataclass(frozen=True)
class Integer(Field):
    """An integer in ``[low, high]`` (no ``high``: ``check_int``'s cap of 2**62)."""

    low: int = 0
    high: int | None = None
    null: bool = False

    def check(self, value: Any, where: str) -> None:
        """An int (not a bool, not 3.0) and in range."""
        if isinstance(value, bool) or not isinstance(value, int):
            raise _fail(where, f"expected an integer{' or null' * self.null}, got {_kind(value)}")
        check_int(where, value, self.low, self.high, error=PolicyError)


@dataclass(frozen=True)
class Boolean(Field):
    """``true`` or ``false``."""

    null: bool = False

    def check(self, value: Any, where: str) -> None:
        """Exactly a JSON boolean."""
        if not isinstance(value, bool):
            raise _fail(where, f"expected true or false{' or null' * self.null}, "
                               f"got {_kind(value)}")


@dataclass(frozen=True)
class Text(Field):
    """A string; ``identifier`` asks for ``[A-Za-z_][A-Za-z0-9_]*`` (it reaches code)."""

    identifier: bool = False
    choices: tuple[str, ...] = ()
    null: bool = False

    def check(self, value: Any, where: str) -> None:
        """A valid Unicode string, an identifier or one of ``choices`` when asked."""
        if not isinstance(value, str):
            raise _fail(where, f"expected a string{' or null' * self.null}, got {_kind(value)}")
        _check_text(value, where)
        if self.identifier and _IDENTIFIER.fullmatch(value) is None:
            raise _fail(where, f"{value!r} is not an identifier ([A-Za-z_][A-Za-z0-9_]*)")
        if self.choices and value not in self.choices:
            raise _fail(where, f"must be one of {', '.join(self.choices)}; got {value!r}")


@dataclass(frozen=True)
class Literal(Field):
    """Exactly one string (the format tag)."""

    value: str

    def check(self, value: Any, where: str) -> None:
        """Equal to ``self.value``."""
        Text()(value, where)
        if value != self.value:
            raise _fail(where, f"expected {self.value!r}, got {value!r}")


@dataclass(frozen=True)
class ListOf(Field):
    """A list whose items all match ``item``; ``nonempty`` refuses ``[]``."""

    item: Field
    nonempty: bool = False
    null: bool = False

    def check(self, value: Any, where: str) -> None:
        """A list, each item checked at ``where[i]``."""
        if not isinstance(value, list):
            raise _fail(where, f"expected a list{' or null' * self.null}, got {_kind(value)}")
        if self.nonempty and not value:
            raise _fail(where, "expected a non-empty list")
        for i, item in enumerate(value):
            self.item(item, f"{where}[{i}]")


@dataclass(frozen=True)
class Object(Field):
    """An object with known keys: ``fields`` maps each key to its type; no other key."""

    fields: Mapping[str, Field]
    required: tuple[str, ...] = ()
    null: bool = False

    def check(self, value: Any, where: str) -> None:
        """No unknown key, no missing required key, every present key checked."""
        if not isinstance(value, dict):
            raise _fail(where, f"expected an object, got {_kind(value)}")
        for key in value:
            if key not in self.fields:
                _check_text(key, where)
                raise _fail(where, f"unknown key {key!r}")
        for key in self.required:
            if key not in value:
                raise _fail(where, f"missing key {key!r}")
        for key, item in value.items():
            self.fields[key](item, f"{where}.{key}")


@dataclass(frozen=True)
class LeafTable(Field):
    """``{"<leaf id>": <leaf>}``: keys are leaf ids written as decimal integers."""

    leaf: Field

    def check(self, value: Any, where: str) -> None:
        """Canonical integer keys (``"01"`` would never match a tree id), leaves checked."""
        if not isinstance(value, dict):
            raise _fail(where, f"expected an object, got {_kind(value)}")
        for key, item in value.items():
            if _LEAF_KEY.fullmatch(key) is None:
                _check_text(key, where)
                raise _fail(where, f"key {key!r} is not a leaf id (a decimal integer >= 0)")
            self.leaf(item, f"{where}.{key}")


@dataclass(frozen=True)
class TreeData(Field):
    """The raw tree: node shapes are ``ir.jsonio``'s, but its numbers and strings are ours.

    Every number in the tree (an integer too) must be a finite double, every string
    encodable, so ``ir.from_json`` never meets a 400-digit constant (whose
    ``float()`` overflows) or ``1e999``. The walk is iterative: trees nest deeply.
    """

    null: bool = field(default=False)

    def check(self, value: Any, where: str) -> None:
        """Walk every JSON node under ``value``."""
        stack: list[tuple[Any, str]] = [(value, where)]
        while stack:
            node, path = stack.pop()
            if isinstance(node, dict):
                for key, item in node.items():
                    _check_text(key, path)
                    stack.append((item, f"{path}.{key}"))
            elif isinstance(node, list):
                stack.extend((item, f"{path}[{i}]") for i, item in enumerate(node))
            elif isinstance(node, str):
                _check_text(node, path)
            elif isinstance(node, int | float) and not isinstance(node, bool):
                check_number(path, node, error=PolicyError)


# --- the document ------------------------------------------------------------------------

_SCORE = Number(null=True)
_COUNT = Integer(null=True)
_INPUT = Object({"name": Text(identifier=True), "label": Text(), "unit": Text(),
                 "low": Number(null=True), "high": Number(null=True)}, required=("name",))
_OUTPUTS = Object({"kind": Text(choices=("discrete", "continuous", "classes", "regression")),
                   "names": ListOf(Text()), "table": ListOf(ListOf(Number())),
                   "units": ListOf(Text())}, required=("kind",))
_TASK = Object({"kind": Text(), "id": Text(), "inputs": ListOf(_INPUT, nonempty=True),
                "features": Text(identifier=True), "outputs": _OUTPUTS},
               required=("inputs", "outputs"))
_LEAF = Object({"action": Integer(null=True), "q": ListOf(Number()),
                "visits": ListOf(Integer()), "coverage": Number(0.0, 1.0, null=True)})
# Review results a rule sheet shows (``dtcc test --noise/--horizon --record``, ``--round``).
_NOISE_POINT = Object({"sigma": Number(0.0), "mean": _SCORE, "std": Number(0.0, null=True),
                       "episodes": _COUNT, "solved_share": Number(0.0, 1.0, null=True)},
                      required=("sigma", "mean"))
_HORIZON = Object({"steps": Integer(1), "mean": _SCORE, "std": Number(0.0, null=True),
                   "min": _SCORE, "episodes": _COUNT}, required=("steps", "mean"), null=True)
_ROUNDED = Object({"from": Number(), "to": Number(), "where": Text()}, required=("from", "to"))
_FIGURES = Object({"noise": Text(null=True), "horizon": Text(null=True),
                   "regions": Text(null=True)}, null=True)
_METRICS = Object({
    "train_mean": _SCORE, "test_mean": _SCORE, "test_std": Number(0.0, null=True),
    "test_episodes": _COUNT, "test_min": _SCORE, "test_max": _SCORE,
    "solved": Boolean(null=True),
    "solved_share": Number(0.0, 1.0, null=True), "complexity_M": _SCORE,
    "depth": _COUNT, "splits": _COUNT, "leaves": _COUNT,
    "robustness": ListOf(_NOISE_POINT, null=True), "horizon": _HORIZON, "figures": _FIGURES,
})
_PROVENANCE = Object({
    "dtcc_version": Text(null=True), "grammar": Text(null=True),
    "grammar_sha256": Text(null=True), "phenotype": Text(null=True),
    "genotype": ListOf(Integer(), null=True), "seed": Integer(null=True),
    "generation": Integer(null=True), "passes": ListOf(Text(), null=True),
    "command": Text(null=True), "rounded": ListOf(_ROUNDED, null=True),
})


@dataclass(frozen=True)
class StageData(Field):
    """A parameterised feature stage's parameters: ``{"kind": <stage>, ...}``.

    Which keys a stage takes, and their types and ranges, are the registered stage's
    (``dtcc.ir.features``: its ``check`` reads them); here only ``kind`` is an identifier and
    every other value plain JSON, its numbers finite and its strings encodable.
    """

    null: bool = field(default=False)

    def check(self, value: Any, where: str) -> None:
        """An object naming its stage; the rest walked like a tree's data."""
        if not isinstance(value, dict):
            raise _fail(where, f"expected an object, got {_kind(value)}")
        if "kind" not in value:
            raise _fail(where, "missing key 'kind'")
        Text(identifier=True)(value["kind"], f"{where}.kind")
        TreeData()(value, where)


DOCUMENT: Final = Object({
    "format": Literal(FORMAT), "task": _TASK, "tree": TreeData(), "leaves": LeafTable(_LEAF),
    "metrics": _METRICS, "provenance": _PROVENANCE, "stage": StageData(null=True),
}, required=("format", "task", "tree"))
"""Every field of ``dtcc.policy/1`` with its type and range (shape in ``DESIGN.md``)."""


# --- entry points ------------------------------------------------------------------------


def _constant(token: str) -> float:
    """``NaN``/``Infinity`` are not JSON; read them so the field check names where they are."""
    return float(token)


def parse(text: str, source: str) -> Any:
    """JSON text to data; every failure is a ``PolicyError`` at ``source``."""
    try:
        return json.loads(text, parse_constant=_constant)
    except json.JSONDecodeError as exc:
        raise PolicyError(f"{source}: {exc.lineno}:{exc.colno}",
                          f"not valid JSON ({exc.msg})") from None
    except RecursionError:
        raise PolicyError(source, "JSON nested too deeply to read") from None
    except ValueError as exc:  # an integer longer than int() converts (4300 digits)
        raise PolicyError(source, f"not a readable JSON number ({str(exc).split(';')[0]})") \
            from None


def check(doc: Any, source: str) -> dict[str, Any]:
    """``doc`` checked against ``DOCUMENT``; errors read ``<source>: <field>: <what>``."""
    try:
        DOCUMENT(doc, "document")
    except PolicyError as exc:
        where = exc.where.removeprefix("document.") if exc.where != "document" else exc.where
        raise PolicyError(f"{source}: {where}", exc.what) from None
    assert isinstance(doc, dict)
    return doc

