"""``dtcc grammar check|sample`` through the real entry point."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.resources import grammar_path

BAD = Path(__file__).parent / "bad"


def _row(out: str, label: str) -> str:
    """The value cell of a statistics table row."""
    line = next(line for line in out.splitlines() if line.startswith(f"│ {label} "))
    return line.rstrip(" │").split()[-1]


def test_check_prints_statistics_and_explains_them(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["grammar", "check", str(grammar_path("cartpole_orthogonal"))]) == 0
    out = capsys.readouterr().out
    assert "ok (start <start>)" in out
    for label, value in [("rules", "9"), ("alternatives", "302"), ("min derivation depth", "4"),
                         ("min codons", "7"), ("expected codons", "inf"), ("warnings", "0"),
                         ("unit productions", "2")]:
        assert _row(out, label) == value, label
    # Issue 10 item 19: the thesis' unit productions are one note saying they are intended,
    # not a warning per rule, and "inf" comes with one line saying what it means.
    assert "warning:" not in out
    notes = [line for line in out.splitlines() if line.startswith("note: ")]
    assert len(notes) == 2
    assert "2 unit productions (<start>, <if>)" in notes[0] and "intended" in notes[0]
    assert "mean number of codons" in notes[1] and "critical or supercritical" in notes[1]


def test_finite_expected_codons_need_no_note(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["grammar", "check", "tabular_classifier"]) == 0
    out = capsys.readouterr().out
    assert _row(out, "expected codons") == "15.1667"
    assert "mean number of codons" not in out


def test_many_warnings_are_counted_not_listed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "dead.bnf"
    path.write_text("<s> ::= x | y\n" + "".join(f"<d{i}> ::= a | b\n" for i in range(50)))
    assert main(["grammar", "check", str(path)]) == 0
    out = capsys.readouterr().out
    warnings = [line for line in out.splitlines() if line.startswith("warning: ")]
    assert len(warnings) == 11 and warnings[-1] == "warning: ... and 40 more like these"
    assert _row(out, "warnings") == "50"


@pytest.mark.parametrize("name", sorted(p.stem for p in grammar_path("x").parent.glob("*.bnf")))
def test_check_succeeds_on_every_shipped_grammar_without_defines(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["grammar", "check", str(grammar_path(name))]) == 0
    out = capsys.readouterr().out
    assert "ok (start <" in out and "expected codons" in out


def test_check_accepts_a_shipped_grammar_by_name(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["grammar", "check", "tabular_classifier"]) == 0
    assert "15.1667" in capsys.readouterr().out


def test_check_error_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    path = BAD / "undefined_nonterminal.bnf"
    assert main(["grammar", "check", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == (
        f"dtcc: error: {path}:1:9: undefined nonterminal <b> (used in <a>)\n"
    )


def test_define_binds_ge_range(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "g.bnf"
    path.write_text("<a> ::= x[<i>] | <a> + <a>\n<i> ::= GE_RANGE:n_inputs\n")
    assert main(["grammar", "check", str(path)]) == 2
    assert "GE_RANGE:n_inputs needs a value" in capsys.readouterr().err
    assert main(["grammar", "check", str(path), "--define", "n_inputs=3"]) == 0
    assert "alternatives" in capsys.readouterr().out
    assert main(["grammar", "sample", str(path), "-D", "n_inputs=3", "-n", "30"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 30 and all("x[" in line for line in lines)
    assert {c for line in lines for c in line if c.isdigit()} <= {"0", "1", "2"}


def test_bad_define_is_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["grammar", "check", "pandemic", "--define", "n_inputs"]) == 2
    assert capsys.readouterr().err == (
        "dtcc: error: --define: expected name=integer, got 'n_inputs'\n"
    )


def test_sample_is_seeded_and_prefix_stable(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["grammar", "sample", "cartpole_orthogonal", "--seed", "7"]
    assert main([*args, "-n", "5"]) == 0
    five = capsys.readouterr().out.splitlines()
    assert main([*args, "-n", "3"]) == 0
    assert capsys.readouterr().out.splitlines() == five[:3]
    assert main(["grammar", "sample", "cartpole_orthogonal", "--seed", "8", "-n", "5"]) == 0
    assert capsys.readouterr().out.splitlines() != five
    assert all(line.startswith("if ") and "<" not in line for line in five)


def test_sample_max_depth_bounds_the_trees(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["grammar", "sample", "battlefield", "-n", "40", "--max-depth", "2"]) == 0
    assert set(capsys.readouterr().out.splitlines()) == {"leaf"}


def test_sample_shows_line_breaks_escaped(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "ml.bnf"
    path.write_text("<a> ::= first\n   second\n")
    assert main(["grammar", "sample", str(path), "-n", "1"]) == 0
    assert capsys.readouterr().out == "first\\nsecond\n"


def test_missing_file_is_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["grammar", "check", "no_such_grammar_anywhere"]) == 2
    assert capsys.readouterr().err == (
        "dtcc: error: no_such_grammar_anywhere: no such file, nor a shipped grammar of that "
        "name (`dtcc grammar list` names them)\n"
    )
    assert main(["grammar", "check", "no/such.bnf"]) == 2
    assert "cannot read grammar" in capsys.readouterr().err


def test_console_script_runs_in_a_subprocess() -> None:
    exe = shutil.which("dtcc") or str(Path(sys.executable).parent / "dtcc")
    ok = subprocess.run([exe, "grammar", "check", "mountaincar_orthogonal"],
                        capture_output=True, text=True, timeout=120, check=False)
    assert ok.returncode == 0, ok.stderr
    assert "min derivation depth" in ok.stdout
    bad = subprocess.run([exe, "grammar", "check", str(BAD / "duplicate_rule.bnf")],
                         capture_output=True, text=True, timeout=120, check=False)
    assert bad.returncode == 2
    assert bad.stderr.strip().endswith(
        "duplicate_rule.bnf:3:1: duplicate rule <a> (first defined at line 1)"
    )
    assert bad.stderr.count("\n") == 1
