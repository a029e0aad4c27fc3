"""``dtcc compile POLICY --target python|c|markdown``: a policy file to deployable files.

Everything is rendered in memory first and only then written, each file atomically, so a
bad name, target or policy leaves the output directory exactly as it was.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from dtcc.artifacts import ensure_writable_dir, write_text

__all__ = ["compile_policy", "register"]


def compile_policy(policy_path: Path, target: str, out_dir: Path, name: str) -> list[Path]:
    """Render ``policy_path`` for ``target`` and write the files into ``out_dir``.

    Returns:
        The written paths, in file-name order.

    Raises:
        DtccError: unreadable or invalid policy, unknown target, bad name, or an output
            directory that cannot be created or written.
    """
    from dtcc.emit import render
    from dtcc.marl.files import is_team_file
    from dtcc.policy import load

    if is_team_file(policy_path):
        from dtcc.marl.cli import compile_team

        return compile_team(policy_path, target, out_dir, name)
    policy = load(policy_path)
    if policy.stage is not None:  # a vision pipeline: its stage is emitted with the tree
        from dtcc.vision.cli import render_pipeline

        files = render_pipeline(policy, target, name)
    else:
        files = render(policy, target, name)
    ensure_writable_dir(out_dir)
    return [write_text(out_dir / file_name, files[file_name]) for file_name in sorted(files)]


def register(app: typer.Typer) -> None:
    """Mount ``compile`` on the ``dtcc`` application."""

    @app.command("compile")
    def compile_command(
        policy: Annotated[Path, typer.Argument(metavar="POLICY",
                                                   help="The *.policy.json file to compile.")],
        target: Annotated[str, typer.Option("--target", "-t",
                                            help="python, c or markdown (the rule sheet).")],
        out_dir: Annotated[Path, typer.Option(
            "--out-dir", "-o", help="Directory to write into (created if missing).")] = Path("."),
        name: Annotated[str, typer.Option(
            "--name", "-n", help="Base name of the files and of the code's prefix.")] = "policy",
    ) -> None:
        """Compile a policy to dependency-free Python, C99, or a Markdown rule sheet."""
        for path in compile_policy(policy, target, out_dir, name):
            typer.echo(f"wrote {path}")
