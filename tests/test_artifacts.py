"""Writing an artefact never damages what is at the path (issue 10, items 1 and 4)."""

import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from dtcc.artifacts import write_text
from dtcc.errors import DtccError

POLICY = Path(__file__).parent / "data" / "quick_cartpole.policy.json"


def test_a_symlink_is_followed_and_kept(tmp_path: Path) -> None:
    target = tmp_path / "real.txt"
    target.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    write_text(link, "new")
    assert link.is_symlink() and target.read_text() == "new"


def test_a_dangling_symlink_creates_its_target(tmp_path: Path) -> None:
    link = tmp_path / "link.txt"
    link.symlink_to(tmp_path / "made.txt")
    write_text(link, "made")
    assert link.is_symlink() and (tmp_path / "made.txt").read_text() == "made"


def test_a_fifo_is_written_through_not_replaced(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    write_text(fifo, "through the pipe")
    reader.join(timeout=10)
    assert got == [b"through the pipe"]
    assert stat.S_ISFIFO(fifo.lstat().st_mode)


def test_dev_null_stays_a_device() -> None:
    write_text("/dev/null", "discarded")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_directory_is_refused_with_one_error(tmp_path: Path) -> None:
    with pytest.raises(DtccError, match="is a directory"):
        write_text(tmp_path, "x")


def test_new_files_get_the_umask_mode_and_old_files_keep_theirs(tmp_path: Path) -> None:
    old = os.umask(0o027)
    try:
        write_text(tmp_path / "new.md", "x")
        kept = tmp_path / "kept.md"
        kept.write_text("y")
        kept.chmod(0o604)
        write_text(kept, "z")
    finally:
        os.umask(old)
    assert (tmp_path / "new.md").stat().st_mode & 0o777 == 0o640
    assert kept.stat().st_mode & 0o777 == 0o604


def test_a_lone_surrogate_is_one_error_not_a_traceback(tmp_path: Path) -> None:
    with pytest.raises(DtccError, match="not valid Unicode"):
        write_text(tmp_path / "x.md", "bad \ud800")
    assert not list(tmp_path.iterdir())


@pytest.mark.e2e
def test_simplify_to_dev_null_and_to_a_directory(tmp_path: Path) -> None:
    run = [sys.executable, "-m", "dtcc.cli", "simplify", str(POLICY), "--episodes", "2", "-o"]
    ok = subprocess.run([*run, "/dev/null"], capture_output=True, text=True, timeout=300)
    assert ok.returncode == 0, ok.stderr
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    bad = subprocess.run([*run, str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert bad.stderr.strip().splitlines()[-1].startswith("dtcc: error: ")
