"""``dtcc verify``: prove or refute a property of a policy for every enforced observation."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import typer

from dtcc.errors import DtccError
from dtcc.kinds.registry import review_policy
from dtcc.review.verify import PATH_SECONDS, Verdict, verify
from dtcc.validate import check_int, check_number

__all__ = ["EXIT", "register"]

EXIT = {"holds": 0, "fails": 1, "unknown": 3, "vacuous": 4}
"""Exit status per verdict (2 is an error, as for every dtcc command)."""


def _text(result: Verdict, names: list[str]) -> str:
    notes = [_note(text, where, result, names) for text, where in result.outside]
    return "\n".join([_verdict(result, names), *notes])


def _bounds(result: Verdict, names: list[str], text: str) -> str:
    """The bounds of the inputs ``text`` names (by name or as ``x[i]``)."""
    read = [i for i, n in enumerate(names)
            if re.search(rf"(?<![A-Za-z0-9_]){re.escape(n)}(?![A-Za-z0-9_])", text)
            or re.search(rf"x\s*\[\s*{i}\s*\]", text)]
    return ", ".join(f"{names[i]} in [{result.box[i][0]:.6g}, {result.box[i][1]:.6g}]"
                     for i in read or range(len(names)))


def _note(text: str, where: str, result: Verdict, names: list[str]) -> str:
    if where == "never":
        return (f"  the assumption {text!r} holds at no observation within {result.bounds} "
                f"({_bounds(result, names, text)})")
    return (f"  the assumption {text!r} reaches outside {result.bounds} and holds at every "
            "observation within them: it restricts nothing")


def _verdict(result: Verdict, names: list[str]) -> str:
    if result.verdict == "vacuous":
        why = ("" if any(where == "never" for _, where in result.outside)
               else "; the assumptions contradict each other there")
        return (f"vacuous: no observation within {result.bounds} satisfies the "
                f"assumptions{why}, so the claim says nothing about the policy")
    if result.verdict == "holds":
        return (f"holds: proven on all {result.paths} paths for every observation within "
                f"{result.bounds} (exact rational LP, float rounding covered)")
    if result.verdict == "unknown":
        tried = result.tried or {}
        parts = ", ".join(f"{tried.get(key, 0)} {label}" for key, label in (
            ("vertices", "vertices of the assumed region"),
            ("hyperplanes", "points on or beside the tests' hyperplanes"),
            ("samples", "seeded samples")))
        return (f"unknown: {result.undecided} of {result.paths} paths not decided "
                f"({_why(result)}); no counterexample in {result.searched} observations "
                f"tried ({parts}) — not a proof")
    assert result.counterexample is not None
    shown = ", ".join(f"{n} = {v!r}" for n, v in zip(names, result.counterexample, strict=True))
    lines = [f"fails: counterexample {shown}", f"  the policy answers {result.answer} "
             f"(leaf {result.leaf})"]
    if result.confirmed is not None:
        lines.append("  confirmed by " + ", ".join(
            f"{k} ({v})" if v is not None else f"{k} (not run: no C compiler)"
            for k, v in result.confirmed.items()))
    return "\n".join(lines)


def _bound(text: str) -> tuple[str, tuple[float, float]]:
    """``NAME=LOW,HIGH`` as the name and its bounds (``inf`` allowed).

    Raises:
        DtccError: the text is not of that form, or a number is NaN.
    """
    name, sep, rest = text.partition("=")
    parts = rest.split(",")
    try:
        if not sep or not name.strip() or len(parts) != 2:
            raise ValueError
        low, high = float(parts[0]), float(parts[1])
    except ValueError:
        raise DtccError("--bound", f"{text!r}: write NAME=LOW,HIGH, e.g. 'worst_area=0,5000'"
                        ) from None
    if math.isnan(low) or math.isnan(high):
        raise DtccError("--bound", f"{text!r}: a bound is NaN")
    return name.strip(), (low, high)


def _why(result: Verdict) -> str:
    """Why paths were left undecided: over the time limit, or tests the LP cannot read."""
    late = result.timed_out
    rest = result.undecided - late
    parts = [f"{late} over the --timeout of {result.timeout:g} s"] if late else []
    return "; ".join(parts + ([f"{rest} with tests the LP cannot read"] if rest else []))


def _verify(
    policy_path: Path = typer.Argument(..., metavar="POLICY",
                                       help="A *.policy.json or *.team.json file."),
    assume: list[str] = typer.Option([], "--assume", help="A condition on the raw inputs, "
                                     "e.g. 'theta > 0.1' (repeat for several)."),
    expect: str = typer.Option(..., "--expect", help="The answer expected, e.g. "
                               "'action == push_right' or 'action != 0'."),
    search: int = typer.Option(2000, "--search", help="Seeded samples the fallback search "
                               "tries (after the region's vertices and the points beside "
                               "each hyperplane) on paths the LP cannot decide."),
    seed: int = typer.Option(0, "--seed", help="Seed of the fallback search."),
    timeout: float = typer.Option(PATH_SECONDS, "--timeout", help="Seconds the proof of one "
                                  "path may take; a path over it is undecided (unknown)."),
    scaled: bool = typer.Option(False, "--scaled", help="The assumptions read the feature "
                                "stage's outputs (e.g. min-max scaled inputs), not raw ones."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    agent: str | None = typer.Option(None, "--agent", help="Team files: the agent whose "
                                     "tree to read (over the 34 stage features)."),
    bound: list[str] = typer.Option([], "--bound", help="NAME=LOW,HIGH: prove within these "
                                    "bounds of an input instead of the task's enforced ones "
                                    "(a tabular policy's default: the training data's range); "
                                    "repeat for several."),
) -> int:
    """Prove (0), refute with a confirmed counterexample (1), unknown (3), vacuous (4)."""
    check_int("--search", search, 0)
    check_int("--seed", seed, 0)
    check_number("--timeout", timeout, 0.0)
    given = dict(_bound(text) for text in bound)
    policy = review_policy(policy_path, agent)
    result = verify(policy, assume, expect, search=search, seed=seed, scaled=scaled,
                    timeout=timeout, bounds=given)
    if as_json:
        typer.echo(json.dumps(result.to_json(), allow_nan=False))
    else:
        typer.echo(_text(result, [s.name for s in policy.program.inputs]))
    return EXIT[result.verdict]


def register(app: typer.Typer) -> None:
    """Add ``verify`` to the CLI."""
    app.command("verify")(_verify)
