"""Files that must never be half-written: atomic text/JSON writes in the target directory.

A crash or Ctrl-C mid-write leaves either the old file or the new one, never a torn one,
because the bytes go to a temporary name in the same directory and ``os.replace`` swaps it in.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

from dtcc.errors import DtccError

__all__ = ["ensure_writable_dir", "write_json", "write_text"]


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` to ``path`` atomically (same-directory temp file + ``os.replace``)."""
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    except OSError as exc:
        raise DtccError(str(directory), f"cannot write here ({exc.strerror})") from exc
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


def write_json(path: str | os.PathLike[str], obj: Any, indent: int | None = 2) -> Path:
    """Write ``obj`` as JSON atomically; floats keep their 17-digit repr.

    ``indent=None`` writes compactly with the C encoder, several times faster: checkpoints,
    written every generation with a whole population, use it.
    """
    text = json.dumps(obj, indent=indent, allow_nan=False,
                      separators=None if indent is not None else (",", ":"))
    return write_text(path, text + "\n")


def ensure_writable_dir(path: str | os.PathLike[str]) -> Path:
    """Create ``path`` if needed and prove it is writable before any long work starts."""
    directory = Path(path)
    try:
        directory.mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=directory, prefix=".probe.", delete=True)
        probe.close()
    except OSError as exc:
        raise DtccError(str(directory),
                        f"output directory is not writable ({exc.strerror})") from None
    return directory
