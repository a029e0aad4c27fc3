"""Files that must never be half-written, and writes that never damage what is there.

A crash or Ctrl-C mid-write leaves either the old file or the new one, never a torn one,
because the bytes go to a temporary name in the same directory and ``os.replace`` swaps it in.
That rename is only ever done over a regular file (or nothing): a symlink is followed and its
target replaced, a character device or FIFO (``/dev/null``, ``/dev/stdout``, a pipe) is
written through, and a directory or other special file is refused with one line. New files
get the mode the user's umask gives (as ``open`` would), not ``mkstemp``'s 0600, so group
reviewers can read a rule sheet.

A command never replaces what the user owns by accident: :func:`check_output`, called before
any work, refuses a path that already exists (a symlink included: it names the link and
where it points) unless the user gave ``--force``, and refuses a path that is the command's
input even with ``--force``. A target that cannot be written (a read-only directory, an
immutable file) is one line naming it.
"""

from __future__ import annotations

import json
import os
import stat
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from dtcc.errors import DtccError

__all__ = ["check_output", "ensure_writable_dir", "write_bytes", "write_json", "write_text"]


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically, or through a device or FIFO."""
    try:
        data = text.encode("utf-8")
    except UnicodeEncodeError as exc:  # a lone surrogate, say
        raise DtccError(str(path), f"text that is not valid Unicode ({exc.reason})") from None
    return write_bytes(path, data)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically, or through it if it is a device or FIFO."""
    target = Path(path)
    kind = _existing_kind(target)
    if kind == "stream":
        return _write_through(target, data)
    if kind == "link":
        target = target.resolve()
    directory = target.parent if str(target.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    except OSError as exc:
        raise DtccError(str(directory), f"cannot write here ({exc.strerror})") from exc
    try:
        os.fchmod(fd, _new_file_mode(target))
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except OSError as exc:  # an immutable file, a full disk: the old file stays as it was
        Path(tmp).unlink(missing_ok=True)
        raise DtccError(str(target), f"cannot write here ({exc.strerror or exc})") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


def check_output(path: str | os.PathLike[str], *, force: bool = False,
                 inputs: Iterable[str | os.PathLike[str]] = ()) -> Path:
    """Refuse, in one line, to write ``path`` over the user's file or into an input.

    A device or FIFO (``/dev/stdout``) is written through and replaces nothing; any other
    existing path (a symlink too) needs ``force``. A path that is one of ``inputs`` (itself
    or through a link) is refused even with ``force``. Call it before the long work.

    Returns:
        ``path`` as a ``Path``.
    """
    target = Path(path)
    for source in inputs:
        if _same_file(target, Path(source)):
            raise DtccError(str(target), f"is the input {source}; write the result to "
                            "another file")
    kind = _existing_kind(target)
    if kind in ("none", "stream") or force:
        return target
    if kind == "link":
        raise DtccError(str(target), f"is a symbolic link to {os.readlink(target)}; give "
                        "--force to replace the file it points to")
    raise DtccError(str(target), "already exists; give --force to replace it")


def _same_file(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` are one file (through links), or would be once written."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return a.resolve() == b.resolve()


def _existing_kind(target: Path) -> str:
    """What is at ``target`` now: none, file, link (to a file or nothing) or stream."""
    try:
        own = target.lstat()
    except FileNotFoundError:
        return "none"
    except OSError as exc:
        raise DtccError(str(target), f"cannot write here ({exc.strerror})") from None
    try:
        mode = target.stat().st_mode
    except FileNotFoundError:  # a dangling link: create its target
        return "link"
    except OSError as exc:
        raise DtccError(str(target), f"cannot write here ({exc.strerror})") from None
    if stat.S_ISDIR(mode):
        raise DtccError(str(target), "is a directory; give a file name")
    if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
        return "stream"
    if not stat.S_ISREG(mode):
        raise DtccError(str(target), "is not a regular file, a device or a FIFO; refusing "
                        "to write to it")
    return "link" if stat.S_ISLNK(own.st_mode) else "file"


def _write_through(target: Path, data: bytes) -> Path:
    """Write into an existing device or FIFO (no rename: it must stay what it is)."""
    try:
        with open(target, "wb") as handle:
            handle.write(data)
    except OSError as exc:
        raise DtccError(str(target), f"cannot write here ({exc.strerror})") from None
    return target


def _new_file_mode(target: Path) -> int:
    """An existing file keeps its mode; a new one gets 0666 minus the umask."""
    try:
        return stat.S_IMODE(target.stat().st_mode)
    except OSError:
        mask = os.umask(0)
        os.umask(mask)
        return 0o666 & ~mask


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
