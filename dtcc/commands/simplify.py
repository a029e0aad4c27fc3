"""``dtcc simplify``: proven and empirical simplification of a policy file, with a report.

What simplification means depends on the artefact's kind (a gymnasium policy replays test
episodes, a table checks its rows, a team simplifies every agent); the kind is found in the
registry, so this module names none of them.
"""

from __future__ import annotations

from pathlib import Path

import typer

from dtcc.artifacts import check_output
from dtcc.kinds.registry import SimplifyRequest, kind_for_artifact
from dtcc.validate import check_int

__all__ = ["register"]

_DATA_HELP = ("CSV table, for tabular policies: score before and after on every row "
              "(training rows included) and check that no decision changed.")


def _simplify(
    policy_path: Path = typer.Argument(..., metavar="POLICY",
                                       help="A *.policy.json or *.team.json file."),
    out: Path = typer.Option(..., "-o", "--out", help="Where to write the simplified policy."),
    episodes: int = typer.Option(100, "--episodes", help="Test episodes for visits and scores."),
    seed: int = typer.Option(0, "--seed", help="Seed of the test episode stream (>= 0)."),
    proof_only: bool = typer.Option(False, "--proof-only", help="Only the proven passes."),
    data: Path | None = typer.Option(None, "--data", help=_DATA_HELP),
    rounded: bool = typer.Option(False, "--round", help="Then round every constant to the "
                                 "shortest decimal that keeps every decision on the test "
                                 "episodes' states (and the test score)."),
    force: bool = typer.Option(False, "--force", help="Replace --out if it is already there "
                               "(never the input)."),
) -> None:
    """Simplify a policy: proven rewrites, then (unless --proof-only) visit pruning.

    A tabular policy has no environment to count visits in: it gets the proven passes only
    (which keep every decision, so its held-out scores stay exact); --data scores it.
    """
    check_int("--episodes", episodes, 1)
    check_int("--seed", seed, 0)
    check_output(out, force=force, inputs=(policy_path,))
    kind, artifact = kind_for_artifact(policy_path)
    kind.simplify(artifact, SimplifyRequest(out, episodes, seed, proof_only, data, rounded,
                                            force))


def register(app: typer.Typer) -> None:
    """Add ``simplify`` to the CLI."""
    app.command("simplify")(_simplify)
