"""Nothing the user owns is lost (issue 25, items 11 and 12).

Every command that writes refuses to replace a file that is already there unless ``--force``
is given, refuses to write into its input even with ``--force``, and an unwritable target is
one line, never a traceback. All through the real CLI on real files.
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from dtcc.cli import main

POLICY = Path(__file__).resolve().parent / "data" / "quick_cartpole.policy.json"
MINE = "# my own file, not dtcc's\n"


@pytest.fixture
def policy(tmp_path: Path) -> Path:
    path = tmp_path / "p.policy.json"
    shutil.copyfile(POLICY, path)
    return path


def _error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert err.startswith("dtcc: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err


def test_simplify_never_writes_into_its_input(policy: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    before = policy.read_bytes()
    for extra in ([], ["--force"]):
        assert main(["simplify", str(policy), "-o", str(policy), "--episodes", "2",
                     *extra]) == 2
        assert "is the input" in _error(capsys)
        assert policy.read_bytes() == before


def test_simplify_refuses_an_existing_file_unless_forced(
        policy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "mine.json"
    out.write_text(MINE)
    assert main(["simplify", str(policy), "-o", str(out), "--episodes", "2"]) == 2
    err = _error(capsys)
    assert str(out) in err and "--force" in err
    assert out.read_text() == MINE
    assert main(["simplify", str(policy), "-o", str(out), "--episodes", "2", "--force"]) == 0
    assert out.read_text() != MINE


def test_simplify_does_not_write_through_a_symlink(
        policy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "mine.json"
    mine.write_text(MINE)
    link = tmp_path / "link.json"
    link.symlink_to(mine)
    assert main(["simplify", str(policy), "-o", str(link), "--episodes", "2"]) == 2
    assert "symbolic link" in _error(capsys)
    assert mine.read_text() == MINE and link.is_symlink()
    into_input = tmp_path / "input_link.json"
    into_input.symlink_to(policy)
    assert main(["simplify", str(policy), "-o", str(into_input), "--force"]) == 2
    assert "is the input" in _error(capsys)


@pytest.mark.parametrize(("target", "existing"), [("python", "policy.py"), ("c", "policy.c"),
                                                  ("markdown", "policy.md")])
def test_compile_keeps_the_users_files(policy: Path, tmp_path: Path, target: str,
                                       existing: str, capsys: pytest.CaptureFixture[str],
                                       monkeypatch: pytest.MonkeyPatch) -> None:
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    (work / existing).write_text(MINE)
    assert main(["compile", str(policy), "--target", target]) == 2
    assert existing in _error(capsys)
    assert sorted(p.name for p in work.iterdir()) == [existing]  # nothing else written
    assert (work / existing).read_text() == MINE
    assert main(["compile", str(policy), "--target", target, "--force"]) == 0
    assert (work / existing).read_text() != MINE


def test_compile_twice_needs_force(policy: Path, tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["compile", str(policy), "--target", "c", "-o", str(out)]) == 0
    assert main(["compile", str(policy), "--target", "c", "-o", str(out)]) == 2
    assert "--force" in _error(capsys)
    assert main(["compile", str(policy), "--target", "c", "-o", str(out), "--force"]) == 0


def test_test_noise_keeps_the_users_png(policy: Path, tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str],
                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    png = tmp_path / "noise.png"
    png.write_bytes(b"my picture")
    args = ["test", str(policy), "--episodes", "2", "--noise", "0,0.1"]
    assert main(args) == 2
    assert "noise.png" in _error(capsys)
    assert png.read_bytes() == b"my picture"
    assert main([*args, "--plot", str(policy), "--force"]) == 2
    assert "is the input" in _error(capsys)
    assert main([*args, "--force"]) == 0
    assert png.read_bytes().startswith(b"\x89PNG")


# ---- item 12: an unwritable target is one line ----------------------------------------

def _chattr(flag: str, path: Path) -> bool:
    tool = shutil.which("chattr")
    if tool is None:
        return False
    return subprocess.run([tool, flag, str(path)], capture_output=True).returncode == 0


@pytest.fixture
def immutable() -> Iterator[list[Path]]:
    """Paths made immutable (``chattr +i``) during a test, released after it."""
    made: list[Path] = []
    yield made
    for path in made:
        _chattr("-i", path)


def _freeze(path: Path, made: list[Path]) -> None:
    if not _chattr("+i", path):
        pytest.skip("chattr +i is not available here")
    made.append(path)


def test_unwritable_targets_are_one_line(policy: Path, tmp_path: Path, immutable: list[Path],
                                         capsys: pytest.CaptureFixture[str]) -> None:
    frozen_file = tmp_path / "frozen.json"
    frozen_file.write_text(MINE)
    _freeze(frozen_file, immutable)
    assert main(["simplify", str(policy), "-o", str(frozen_file), "--episodes", "2",
                 "--force"]) == 2
    assert "frozen.json" in _error(capsys)
    frozen_dir = tmp_path / "frozen_dir"
    frozen_dir.mkdir()
    (frozen_dir / "policy.py").write_text(MINE)
    _freeze(frozen_dir / "policy.py", immutable)
    assert main(["compile", str(policy), "--target", "python", "-o", str(frozen_dir),
                 "--force"]) == 2
    assert "policy.py" in _error(capsys)
    _freeze(frozen_dir, immutable)
    assert main(["simplify", str(policy), "-o", str(frozen_dir / "s.json"),
                 "--episodes", "2"]) == 2
    _error(capsys)
    assert main(["test", str(policy), "--episodes", "2", "--noise", "0,0.1",
                 "--plot", str(frozen_dir / "sub" / "n.png")]) == 2
    _error(capsys)


def test_record_into_an_unwritable_policy_is_one_line(
        policy: Path, tmp_path: Path, immutable: list[Path],
        capsys: pytest.CaptureFixture[str]) -> None:
    _freeze(policy, immutable)
    assert main(["test", str(policy), "--episodes", "2", "--noise", "0,0.1", "--plot",
                 str(tmp_path / "n.png"), "--record"]) == 2
    assert policy.name in _error(capsys)
