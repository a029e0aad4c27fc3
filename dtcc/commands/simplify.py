"""``dtcc simplify``: proven and empirical simplification of a policy file, with a report.

What simplification means depends on the artefact's kind (a gymnasium policy replays test
episodes, a table checks its rows, a team simplifies every agent); the kind is found in the
registry, so this module names none of them.
"""

from __future__ import annotations

from pathlib import Path

import typer

from dtcc.artifacts import check_output
from dtcc.errors import ConfigError
from dtcc.kinds.registry import SimplifyRequest, kind_for_artifact
from dtcc.validate import check_episodes, check_int

__all__ = ["register"]

_MODES = ("empirical", "proven")

_DATA_HELP = ("CSV table, for tabular policies: score before and after on every row "
              "(training rows included) and check that no decision changed.")


def _simplify(
    ctx: typer.Context,
    policy_path: Path = typer.Argument(..., metavar="POLICY",
                                       help="A *.policy.json or *.team.json file."),
    out: Path = typer.Option(..., "-o", "--out", help="Where to write the simplified policy."),
    episodes: int = typer.Option(100, "--episodes", help="Test episodes for visits and scores."),
    seed: int = typer.Option(0, "--seed", help="Seed of the test episode stream (>= 0)."),
    proof_only: bool = typer.Option(False, "--proof-only", help="Only the proven passes."),
    data: Path | None = typer.Option(None, "--data", help=_DATA_HELP),
    rounded: bool = typer.Option(
        False, "--round", help="[proven] Then round every constant to its shortest decimal: "
        "--round alone (empirical) keeps every decision on the test episodes' states; "
        "--round proven only within the slack each node's path leaves in the enforced bounds "
        "(no decision changes anywhere in them). Both modes' counts are reported."),
    force: bool = typer.Option(False, "--force", help="Replace --out if it is already there "
                               "(never the input)."),
) -> None:
    """Simplify a policy: proven rewrites, then (unless --proof-only) visit pruning.

    A tabular policy has no environment to count visits in: it gets the proven passes only
    (which keep every decision, so its held-out scores stay exact); --data scores it.
    """
    check_episodes("--episodes", episodes)
    check_int("--seed", seed, 0)
    policy_path, mode = _mode(policy_path, list(ctx.args), rounded)
    check_output(out, force=force, inputs=(policy_path,))
    kind, artifact = kind_for_artifact(policy_path)
    kind.simplify(artifact, SimplifyRequest(out, episodes, seed, proof_only, data,
                                            rounded, force, mode))


def _mode(policy_path: Path, extra: list[str], rounded: bool) -> tuple[Path, str]:
    """The policy and the rounding mode: ``--round`` alone is empirical, ``--round proven``.

    The mode word reaches the command as a second positional argument (``--round`` stays
    a flag, so ``--round`` alone works as before); it may stand before or after POLICY.

    Raises:
        ConfigError: a mode other than ``empirical``/``proven``, a mode without ``--round``,
            or another stray argument.
    """
    words = [str(policy_path), *extra]
    if len(words) == 1:
        return policy_path, "empirical"
    modes = [w for w in words if w in _MODES and not Path(w).is_file()]
    if not rounded or len(words) != 2 or len(modes) != 1:
        stray = next((w for w in words[1:] if w not in _MODES), words[-1])
        raise ConfigError("--round", f"{stray!r}: write --round (empirical) or --round proven"
                          if rounded else f"unexpected argument {stray!r}")
    other = next(w for w in words if w != modes[0])
    return Path(other), modes[0]


def register(app: typer.Typer) -> None:
    """Add ``simplify`` to the CLI."""
    app.command("simplify", context_settings={"allow_extra_args": True})(_simplify)
