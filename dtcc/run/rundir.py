"""The RunDir seam: one run directory implementation for every run kind.

What every run directory holds, whatever the kind::

    .dtcc-run          marker and lock: which run owns the directory (pid, command, kind)
    config.toml        the resolved configuration, every default written out
    checkpoint.json    the search state and how many log rows it implies, written atomically
    log.jsonl          one JSON row per generation, exact, appended
    log.csv            the same rows for people and spreadsheets, appended

Plus each kind's outputs (``best.policy.json``, figures, compiled code) written through
:meth:`RunDir.file`. The rules, so that nothing a user has is ever damaged:

* A run holds an OS lock (``flock``) on ``.dtcc-run`` from :meth:`RunDir.open` until its
  loop returns (or its ``with`` block ends); a second run on the same directory fails with
  one line naming the first. The kernel drops the lock when its process dies, so a stale
  marker never blocks anything.
* A directory that holds files but is not a dtcc run is refused unless ``force``; a run
  with a checkpoint is refused unless ``resume`` (or ``force``, which starts over).
* A checkpoint costs the same at generation 2 000 as at generation 1: the state file holds
  the search's state and a row count, and the log files are appended by the rows since the
  last checkpoint (a 2 000-generation MountainCar run used to re-encode its whole log into
  every checkpoint, ``benchmarks/checkpoint.py``). ``log.jsonl`` is appended and synced
  *before* the checkpoint that counts its rows is swapped in, so the checkpoint never
  counts a row the log lacks; rows after the count (a kill between the two) and a torn last
  line are ignored, and on resume both logs are rewritten from the counted rows at once.
  Checkpoints of format ``dtcc.checkpoint/2`` (the log inside) still resume. Temporary
  files left by a killed write are removed when the next run opens the directory.
"""

from __future__ import annotations

import csv
import fcntl
import io
import json
import os
import socket
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dtcc.artifacts import ensure_writable_dir, write_json, write_text
from dtcc.errors import DtccError

__all__ = ["CHECKPOINT_FORMAT", "Legacy", "LogRows", "RunDir", "Saved"]

CHECKPOINT_FORMAT = "dtcc.checkpoint/3"
INLINE_LOG_FORMAT = "dtcc.checkpoint/2"
"""The previous format: the same fields, with the whole log inside as ``log``."""
MARKER = ".dtcc-run"
LogRows = list[dict[str, Any]]


@dataclass(frozen=True)
class Saved:
    """What a checkpoint gives back: the kind's search state and the log so far."""

    state: dict[str, Any]
    rows: LogRows

    def part(self, key: str) -> dict[str, Any]:
        """One object of the state (a search's own state), or one clear error."""
        value = self.state.get(key)
        if not isinstance(value, dict):
            raise DtccError("checkpoint.json", f"corrupted checkpoint ({key} state is missing "
                            "or not an object)")
        return value


Legacy = Callable[[dict[str, Any]], tuple[str, Saved] | None]
"""Reads a checkpoint of an older format: (its fingerprint, what it saved), or None."""


class RunDir:
    """A run directory: lock, start or resume, checkpoints, log, and the outputs' paths."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.config = self.path / "config.toml"
        self.log = self.path / "log.csv"
        self.rows = self.path / "log.jsonl"
        self.checkpoint = self.path / "checkpoint.json"
        self.policy = self.path / "best.policy.json"
        self.plot = self.path / "fitness.png"
        self.actions_plot = self.path / "actions.png"
        self.simplified = self.path / "simplified.policy.json"
        self.kind = ""
        self.stamp = ""
        """Fingerprint of the configuration this run's checkpoints carry."""
        self._lock: int | None = None
        self._entered = 0
        self._logged = 0
        """Rows already in ``log.jsonl`` and ``log.csv`` (a prefix of the run's rows)."""

    def file(self, name: str) -> Path:
        """The path of one of the run's outputs."""
        return self.path / name

    def open(self, kind: str, config_text: str, fingerprint: str, *, resume: bool,
             force: bool = False, legacy: Legacy | None = None) -> Saved | None:
        """Lock the directory and start a new run (None) or return the one to resume."""
        ensure_writable_dir(self.path)
        had_run = self.checkpoint.exists() or (self.path / MARKER).exists()
        foreign = [p.name for p in sorted(self.path.iterdir())
                   if p.name != MARKER and not _is_temporary(p.name)]
        if foreign and not had_run and not force:  # refused before the marker is made
            shown = ", ".join(foreign[:4]) + (", ..." if len(foreign) > 4 else "")
            raise DtccError(str(self.path), f"is not empty and not a dtcc run ({shown}); "
                            "choose another --out, or pass --force to write into it")
        self._acquire(kind)
        try:
            return self._start_or_resume(kind, config_text, fingerprint, resume, force,
                                         legacy)
        except BaseException:
            self.close()
            raise

    def _start_or_resume(self, kind: str, config_text: str, fingerprint: str, resume: bool,
                         force: bool, legacy: Legacy | None) -> Saved | None:
        self._clean_temporaries()
        self.kind, self.stamp = kind, fingerprint
        if resume:
            saved = self._read(legacy)
            self._rewrite_logs(saved.rows)
            return saved
        if self.checkpoint.exists() and not force:
            raise DtccError(str(self.path), "already holds a run; pass --resume to continue "
                            "it, --force to start over, or choose another --out")
        if force:
            self.checkpoint.unlink(missing_ok=True)
        self._rewrite_logs([])
        write_text(self.config, config_text)
        return None

    def _rewrite_logs(self, rows: LogRows) -> None:
        """Both log files hold exactly ``rows`` (a new run: none; a resume: the counted)."""
        write_text(self.rows, "".join(_json_line(row) for row in rows))
        write_text(self.log, _csv(rows))
        self._logged = len(rows)

    def save(self, state: Mapping[str, Any], rows: LogRows) -> None:
        """Persist a generation: the new rows, then the checkpoint counting them.

        ``rows`` is the whole log so far, which only ever grows; only the rows since the
        last call are written, so the cost does not grow with the run.
        """
        if len(rows) < self._logged:
            raise DtccError(str(self.checkpoint), f"a log of {len(rows)} rows cannot follow "
                            f"one of {self._logged}")
        new = rows[self._logged:]
        if new:
            _append(self.rows, "".join(_json_line(row) for row in new), sync=True)
        write_json(self.checkpoint, {"format": CHECKPOINT_FORMAT, "kind": self.kind,
                                     "config": self.stamp, "state": dict(state),
                                     "log_rows": len(rows)}, indent=None)
        if new:
            _append(self.log, _csv(new, header=self._logged == 0), sync=False)
        self._logged = len(rows)

    def close(self) -> None:
        """Release the lock (also released by the kernel when the process ends)."""
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None

    def release(self) -> None:
        """A run kind's loop has returned: drop the lock unless a ``with`` block holds it.

        ``with RunDir(path) as run_dir:`` keeps the directory locked across the search and
        whatever the caller writes after it (the CLI's tested policy and compiled code).
        """
        if not self._entered:
            self.close()

    def __enter__(self) -> RunDir:
        self._entered += 1
        return self

    def __exit__(self, *exc: object) -> None:
        self._entered -= 1
        if not self._entered:
            self.close()

    def __del__(self) -> None:
        self.close()

    def _acquire(self, kind: str) -> None:
        if self._lock is not None:
            return
        marker = self.path / MARKER
        try:
            fd = os.open(marker, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise DtccError(str(marker), f"cannot create the run's lock ({exc.strerror})"
                            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = _holder(fd)
            os.close(fd)
            raise DtccError(str(self.path), f"is in use by another dtcc run ({holder}); wait "
                            "for it to end or choose another --out") from None
        info = {"pid": os.getpid(), "host": socket.gethostname(), "kind": kind,
                "command": " ".join(sys.argv), "started": time.strftime("%Y-%m-%d %H:%M:%S")}
        os.ftruncate(fd, 0)
        os.pwrite(fd, (json.dumps(info) + "\n").encode("utf-8"), 0)
        self._lock = fd

    def _clean_temporaries(self) -> None:
        for path in self.path.iterdir():
            if _is_temporary(path.name):
                path.unlink(missing_ok=True)

    def _read(self, legacy: Legacy | None) -> Saved:
        where = str(self.checkpoint)
        try:
            data = json.loads(self.checkpoint.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise DtccError(where, "no checkpoint to resume (start the run without --resume)"
                            ) from None
        except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
            raise DtccError(where, f"corrupted checkpoint ({exc})") from None
        if not isinstance(data, dict):
            raise DtccError(where, "corrupted checkpoint (not a JSON object)")
        known = (CHECKPOINT_FORMAT, INLINE_LOG_FORMAT)
        old = legacy(data) if legacy is not None and data.get("format") not in known else None
        if old is not None:
            stamp, saved = old
        else:
            stamp, saved = self._current(data, where)
        if stamp != self.stamp:
            raise DtccError(where, "was written by a different configuration; resume with the "
                            "run's own config.toml")
        return saved

    def _current(self, data: dict[str, Any], where: str) -> tuple[str, Saved]:
        form = data.get("format")
        if form not in (CHECKPOINT_FORMAT, INLINE_LOG_FORMAT):
            raise DtccError(where, f"not a {CHECKPOINT_FORMAT} checkpoint of this dtcc "
                            f"version (format {str(form)[:40]!r})")
        if data.get("kind") != self.kind:
            raise DtccError(where, f"holds a {str(data.get('kind'))[:20]!r} run, not a "
                            f"{self.kind!r} one")
        state = data.get("state")
        if not isinstance(state, dict):
            raise DtccError(where, "corrupted checkpoint (state is not an object)")
        rows = data.get("log") if form == INLINE_LOG_FORMAT else \
            self._counted_rows(data.get("log_rows"), where)
        return str(data.get("config")), Saved(state, check_rows(rows, where))

    def _counted_rows(self, count: object, where: str) -> list[Any]:
        """The first ``count`` rows of ``log.jsonl`` (later ones no checkpoint counted)."""
        if not isinstance(count, int) or isinstance(count, bool) or count < 0:
            raise DtccError(where, "corrupted checkpoint (log_rows is not a row count)")
        try:
            with self.rows.open("rb") as handle:
                lines = [line for _, line in zip(range(count), handle, strict=False)]
        except FileNotFoundError:
            lines = []
        except OSError as exc:
            raise DtccError(str(self.rows), f"cannot read the run's log ({exc.strerror})"
                            ) from None
        if len(lines) < count or (lines and not lines[-1].endswith(b"\n")):
            raise DtccError(str(self.rows), f"holds fewer rows than the {count} its "
                            "checkpoint counts; the run cannot resume exactly")
        try:
            return [json.loads(line) for line in lines]
        except ValueError as exc:
            raise DtccError(str(self.rows), f"corrupted log ({exc})") from None


def check_rows(rows: object, where: str) -> LogRows:
    """The checkpoint's log: a list of rows, each numbers by column name."""
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise DtccError(where, "corrupted checkpoint (log is not a list of rows)")
    for row in rows:
        if not all(isinstance(v, int | float) and not isinstance(v, bool)
                   for v in row.values()):
            raise DtccError(where, "corrupted checkpoint (a log value is not a number)")
        if row.keys() != rows[0].keys():
            raise DtccError(where, "corrupted checkpoint (log rows differ in their columns)")
    return list(rows)


def rows_from_lists(rows: object, columns: Sequence[str], where: str) -> LogRows:
    """Old checkpoints stored log rows as lists in a known column order."""
    if not isinstance(rows, list) or any(not isinstance(r, list) or len(r) != len(columns)
                                         for r in rows):
        raise DtccError(where, "corrupted checkpoint (log rows of the wrong shape)")
    return check_rows([dict(zip(columns, r, strict=True)) for r in rows], where)


def _holder(fd: int) -> str:
    try:
        info = json.loads(os.pread(fd, 4096, 0).decode("utf-8"))
        return f"pid {int(info['pid'])} on {info['host']}, started {info['started']}: " \
               f"{str(info['command'])[:120]}"
    except (OSError, ValueError, KeyError, TypeError):
        return "its details are unreadable"


def _is_temporary(name: str) -> bool:
    """Names ``dtcc.artifacts.write_text`` gives its temporary files."""
    return name.startswith(".") and name.endswith(".tmp")


def _csv(rows: LogRows, header: bool = True) -> str:
    out = io.StringIO()
    if rows:
        writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
        if header:
            writer.writeheader()
        writer.writerows(rows)
    return out.getvalue()


def _json_line(row: Mapping[str, Any]) -> str:
    """One log row as ``log.jsonl`` holds it (floats keep their 17-digit repr)."""
    return json.dumps(row, allow_nan=False, separators=(",", ":")) + "\n"


def _append(path: Path, text: str, *, sync: bool) -> None:
    """Append ``text`` to ``path`` (synced to disk first if ``sync``)."""
    try:
        with path.open("a", encoding="utf-8") as handle:
            handle.write(text)
            if sync:
                handle.flush()
                os.fsync(handle.fileno())
    except OSError as exc:
        raise DtccError(str(path), f"cannot append the run's log ({exc.strerror})") from None
