"""``dtcc compile``: writes the rendered files, or nothing at all and exit status 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from dtcc.cli import main
from tests.emit import policies


@pytest.fixture
def policy_file(tmp_path: Path) -> Path:
    path = tmp_path / "cartpole.policy.json"
    policies.cartpole().save(path)
    return path


@pytest.mark.parametrize(("target", "files"), [
    ("python", ["pilot.py"]), ("c", ["pilot.c", "pilot.h"]), ("markdown", ["pilot.md"]),
])
def test_compile_writes_the_files(policy_file: Path, tmp_path: Path, target: str,
                                  files: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    status = main(["compile", str(policy_file), "--target", target, "--out-dir", str(out),
                   "--name", "pilot"])
    assert status == 0
    assert sorted(p.name for p in out.iterdir()) == files
    printed = capsys.readouterr().out
    assert all(f"wrote {out / name}" in printed for name in files)


def test_defaults_are_policy_in_the_current_directory(policy_file: Path, tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["compile", str(policy_file), "--target", "python"]) == 0
    assert (tmp_path / "policy.py").is_file()


@pytest.mark.parametrize(("args", "message"), [
    (["--target", "java"], "unknown target 'java' (known: python, c, markdown)"),
    (["--target", "python", "--name", "class"], "'class' is a keyword"),
    (["--target", "c", "--name", "my-policy"], "'my-policy' is not an identifier"),
])
def test_bad_options_fail_cleanly(policy_file: Path, tmp_path: Path, args: list[str],
                                  message: str, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    status = main(["compile", str(policy_file), "--out-dir", str(out), *args])
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith("dtcc: error: ") and message in err and err.count("\n") == 1
    assert not out.exists()


def test_missing_policy_fails_cleanly(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["compile", str(tmp_path / "nope.json"), "--target", "c",
                   "--out-dir", str(tmp_path)])
    assert status == 2 and "cannot read" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_invalid_policy_leaves_old_files_alone(tmp_path: Path) -> None:
    bad = tmp_path / "bad.policy.json"
    bad.write_text('{"format": "dtcc.policy/0"}', encoding="utf-8")
    old = tmp_path / "policy.py"
    old.write_text("# old\n", encoding="utf-8")
    assert main(["compile", str(bad), "--target", "python", "--out-dir", str(tmp_path)]) == 2
    assert old.read_text(encoding="utf-8") == "# old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.policy.json", "policy.py"]


@pytest.mark.e2e
def test_compiled_module_runs_as_a_script(policy_file: Path, tmp_path: Path) -> None:
    assert main(["compile", str(policy_file), "--target", "python",
                 "--out-dir", str(tmp_path)]) == 0
    script = str(tmp_path / "policy.py")
    ok = subprocess.run([sys.executable, "-I", "-S", script, "0.1", "0.0", "0.02", "0.3"],
                        capture_output=True, text=True, timeout=60)
    assert (ok.returncode, ok.stdout) == (0, "push right\n")
    bad = subprocess.run([sys.executable, "-I", "-S", script, "0.1", "zero"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and bad.stderr.startswith("usage: ")
