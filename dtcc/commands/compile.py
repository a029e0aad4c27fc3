"""``dtcc compile POLICY --target python|c|markdown``: a policy file to deployable files.

Everything is rendered in memory first and only then written, each file atomically, so a
bad name, target or policy leaves the output directory exactly as it was. A file that is
already there (the user's own ``policy.py``, or an earlier compile) is not replaced without
``--force``, and none is written until all are known to be writable. The artefact's kind
(found in the registry) renders it; this module names no kind.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from dtcc.artifacts import check_output, ensure_writable_dir, write_text

__all__ = ["compile_policy", "register"]


def compile_policy(policy_path: Path, target: str, out_dir: Path, name: str,
                   force: bool = False) -> list[Path]:
    """Render ``policy_path`` for ``target`` and write the files into ``out_dir``.

    Returns:
        The written paths, in file-name order.

    Raises:
        DtccError: unreadable or invalid policy, unknown target, bad name, an output
            directory that cannot be created or written, or (without ``force``) an output
            file that already exists.
    """
    from dtcc.kinds.registry import kind_for_artifact

    kind, artifact = kind_for_artifact(policy_path)
    files = kind.render(artifact, target, name)
    for file_name in sorted(files):
        check_output(out_dir / file_name, force=force, inputs=(policy_path,))
    ensure_writable_dir(out_dir)
    return [write_text(out_dir / file_name, files[file_name]) for file_name in sorted(files)]


def register(app: typer.Typer) -> None:
    """Mount ``compile`` on the ``dtcc`` application."""

    @app.command("compile")
    def compile_command(
        policy: Annotated[Path, typer.Argument(
            metavar="POLICY", help="The *.policy.json or *.team.json file to compile.")],
        target: Annotated[str, typer.Option("--target", "-t",
                                            help="python, c or markdown (the rule sheet).")],
        out_dir: Annotated[Path, typer.Option(
            "--out-dir", "-o", help="Directory to write into (created if missing).")] = Path("."),
        name: Annotated[str, typer.Option(
            "--name", "-n", help="Base name of the files and of the code's prefix.")] = "policy",
        force: Annotated[bool, typer.Option(
            "--force", help="Replace files that are already there.")] = False,
    ) -> None:
        """Compile a policy to dependency-free Python, C99, or a Markdown rule sheet."""
        for path in compile_policy(policy, target, out_dir, name, force):
            typer.echo(f"wrote {path}")
