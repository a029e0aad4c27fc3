"""``dtcc test``: greedy test of a policy file on fresh episodes, or on a CSV table.

The artefact's kind (found in the registry) runs the test and prints its figures; this
module only reads the options.
"""

from __future__ import annotations

from pathlib import Path

import typer

from dtcc.kinds.registry import TestRequest, kind_for_artifact
from dtcc.tasks.imports import allow_imports
from dtcc.validate import check_episodes

__all__ = ["register"]

_NOISE_HELP = ("σ of Gaussian input noise; several as '0,0.01,0.02' give the noise curve "
               "(thesis Figure 3.13): a table and a PNG.")


def _test(
    policy_path: Path = typer.Argument(..., metavar="POLICY",
                                       help="A *.policy.json or *.team.json file."),
    episodes: int = typer.Option(100, "--episodes", help="Test episodes."),
    seed: int = typer.Option(0, "--seed", help="Seed of the test episode stream (>= 0)."),
    noise: str = typer.Option("0", "--noise", help=_NOISE_HELP),
    horizon: int | None = typer.Option(None, "--horizon", help="Run episodes for up to N "
                                       "steps (thesis Figures 3.11-3.12): a table and a PNG."),
    plot: Path | None = typer.Option(None, "--plot", help="Where the curve's PNG goes "
                                     "(default noise.png / horizon.png here)."),
    regions: bool = typer.Option(False, "--regions", help="Plot the decision regions over "
                                 "the tree's one or two inputs (or --inputs) with the test "
                                 "episodes' states (default regions.png here)."),
    inputs: str | None = typer.Option(None, "--inputs", help="The pair for --regions, e.g. "
                                      "'theta,omega'; other inputs at the states' medians."),
    record: bool = typer.Option(False, "--record", help="Record the curve in POLICY, so its "
                                "rule sheet shows it."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    data: Path | None = typer.Option(
        None, "--data", help="CSV table (tabular policies); every row is scored, training "
                             "rows included (the policy does not record its held-out fold)."),
    baseline: str | None = typer.Option(None, "--baseline", help="Teams and vision "
                                        "pipelines: 'random' tests random actions on the same "
                                        "seeds instead."),
    max_cycles: int | None = typer.Option(None, "--max-cycles", help="Teams: steps per test "
                                          "episode (default: the team file's, 500)."),
    max_steps: int | None = typer.Option(None, "--max-steps", help="Vision pipelines: cap "
                                         "each episode at N steps (default: full episodes)."),
    force: bool = typer.Option(False, "--force", help="Replace the PNG if it is already "
                               "there."),
    allow_import: list[str] = typer.Option([], "--allow-import", metavar="MODULE", help=
        "Let the file's task id 'MODULE:...' import MODULE and run its code (repeatable)."),
) -> None:
    """Test a policy greedily (learning off), or score a tabular one on a CSV table.

    A team file (``*.team.json``) gets Table 6.5's figures over the test episodes. Every kind
    reports ``mean``, ``std``, ``episodes`` and ``seed`` under ``--json``, plus its own.
    """
    check_episodes("--episodes", episodes)
    allow_imports(allow_import)
    kind, artifact = kind_for_artifact(policy_path)
    kind.test(artifact, TestRequest(episodes, seed, as_json, baseline, noise, horizon, plot,
                                    regions, inputs, record, data, max_cycles, max_steps,
                                    force))


def register(app: typer.Typer) -> None:
    """Add ``test`` to the CLI."""
    app.command("test")(_test)
