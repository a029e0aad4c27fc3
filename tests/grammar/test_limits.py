"""Issue 10, grammar items: size (9), hostile values (10), `grammar list` (17), progress (16).

The CLI cases run the real console entry point in a subprocess: a user error is one line
``dtcc: error: ...`` on stderr with exit status 2, never a traceback.
"""

from __future__ import annotations

import io
import subprocess
import sys
import textwrap
import time
from contextlib import redirect_stderr
from pathlib import Path

import numpy as np
import pytest

from dtcc.commands.grammar import StageLog
from dtcc.grammar import loads
from dtcc.resources import grammar_path, shipped_grammars

CHAIN_RULES = 20_000
WIDE_ALTERNATIVES = 150_000


def _dtcc(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "dtcc.cli", *args],
        capture_output=True, text=True, timeout=timeout, check=False,
    )


def _one_error_line(done: subprocess.CompletedProcess[str], expected: str) -> None:
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("dtcc: error: ")
    assert expected in done.stderr
    assert done.stdout == ""


def write_chain(path: Path, n: int = CHAIN_RULES) -> Path:
    """``<r0> ::= x <r1>`` ... ``<rn-1> ::= x``: n rules, each calling the next (~430 KB)."""
    lines = [f"<r{i}> ::= x <r{i + 1}>\n" for i in range(n - 1)] + [f"<r{n - 1}> ::= x\n"]
    path.write_text("".join(lines))
    return path


def write_wide(path: Path, n: int = WIDE_ALTERNATIVES) -> Path:
    """One rule of n terminal alternatives ``t0 | t1 | ...`` (~1.4 MB)."""
    path.write_text("<a> ::= " + " | ".join(f"t{i}" for i in range(n)) + "\n")
    return path


_MEASURE = textwrap.dedent("""
    import contextlib, io, resource, sys, time
    from dtcc.commands.grammar import check
    wall, cpu = time.perf_counter(), time.process_time()
    with contextlib.redirect_stdout(io.StringIO()) as out:
        check(sys.argv[1], [])
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    # VmHWM is this process image's own peak; ru_maxrss also keeps the peak of the process
    # that forked it (Linux carries it across exec), here the whole pytest process.
    try:
        with open("/proc/self/status") as status:
            peak_mb = next(int(line.split()[1]) for line in status
                           if line.startswith("VmHWM:")) / 1024
    except (OSError, StopIteration):
        peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(wall, cpu, peak_mb, out.getvalue().count("\\n"))
""")


@pytest.mark.parametrize("shape", ["chain", "wide"])
def test_large_grammars_load_and_check_in_linear_time(shape: str, tmp_path: Path) -> None:
    # Item 9: a 20 000-rule chain took > 100 s and 9.6 GB (a dense 20 000² matrix), and a
    # 150 000-alternative rule 226 s (a quadratic tuple rebuild, then Lark's tree).  Goal
    # ~2 s and 200 MB.  The work is bounded by CPU time, which other processes on a shared
    # machine barely move; wall time only has to rule out a hang.
    path = (write_chain if shape == "chain" else write_wide)(tmp_path / f"{shape}.bnf")
    done = subprocess.run([sys.executable, "-c", _MEASURE, str(path)], capture_output=True,
                          text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    wall, cpu, peak_mb, lines = done.stdout.split()
    assert float(cpu) < 10, f"grammar check of the {shape} took {cpu} s of CPU"
    assert float(wall) < 30, f"grammar check of the {shape} took {wall} s"
    assert float(peak_mb) < 400, f"grammar check of the {shape} peaked at {peak_mb} MB"
    assert int(lines) < 40  # 20 000 unit productions are one note, not 20 000 lines


def test_a_syntax_error_at_the_end_of_a_large_file_is_found_quickly(tmp_path: Path) -> None:
    from dtcc.errors import GrammarError
    from dtcc.grammar import load

    path = write_wide(tmp_path / "wide.bnf")
    path.write_text(path.read_text() + "<b> : y\n")
    start = time.process_time()
    with pytest.raises(GrammarError, match=r"wide\.bnf:2:1: missing '::=' after the rule name"):
        load(path)
    assert time.process_time() - start < 10  # Lark's tree of the whole file took ~15 s


def test_chain_statistics_are_exact(tmp_path: Path) -> None:
    from dtcc.grammar import load

    stats = load(write_chain(tmp_path / "chain.bnf", 3000)).stats()
    assert (stats.rules, stats.min_depth, stats.min_codons) == (3000, 3000, 3000)
    assert stats.expected_codons == pytest.approx(3000)


def test_a_long_recursive_cycle_is_reported_not_solved(tmp_path: Path) -> None:
    # 1 000 mutually recursive rules: the exact analysis would be a dense 1 000² problem.
    n = 1000
    text = "".join(f"<r{i}> ::= x | y <r{(i + 1) % n}>\n" for i in range(n))
    path = tmp_path / "cycle.bnf"
    path.write_text(text)
    done = _dtcc("grammar", "check", str(path))
    assert done.returncode == 0, done.stderr
    assert "expected codons not computed: a cycle of more than 400" in done.stdout


def test_a_huge_lazy_grid_loads_maps_and_samples() -> None:
    # 10^18 points fit in a codon; they are never materialised.
    grammar = loads("<a> ::= x=<c>\n<c> ::= RANGE(0, 1e9, 1e-9)\n")
    assert grammar.stats().alternatives == 1 + 10**18
    mapped = grammar.map([0, 123_456_789_012])
    assert mapped is not None and mapped.phenotype == "x=123.456789012"
    assert grammar.sample(np.random.default_rng(0)).startswith("x=")


@pytest.mark.parametrize(
    ("rule", "expected"),
    [
        ("RANGE(0, 1e12, 1e-9)", "RANGE(0, 1e12, 1e-9) has about 10^21 points, more than a rule"),
        ("RANGE(0, 1e999999999, 1)", "has more than 300 digits or an exponent beyond"),
        ("RANGE(0, 1, 0." + "0" * 400 + "1)", "has more than 300 digits"),
        ("GE_RANGE:" + "9" * 5000, "must be <= 4611686018427387904, got an integer of about"),
        ("GE_RANGE:4611686018427387905", "must be <= 4611686018427387904"),
        ("RANGE(0, 3e18, 1) | RANGE(0, 3e18, 1)", "has more than 2^62 productions"),
    ],
)
def test_oversized_ranges_are_one_line(rule: str, expected: str, tmp_path: Path) -> None:
    path = tmp_path / "g.bnf"
    path.write_text(f"<a> ::= v <c>\n<c> ::= {rule}\n")
    done = _dtcc("grammar", "check", str(path))
    _one_error_line(done, expected)
    assert f"{path}:2:" in done.stderr


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["check", "{ge}", "--define", "n_inputs=99999999999999999999"],
         "--define n_inputs: must be <= 4611686018427387904"),
        (["check", "{ge}", "--define", "n_inputs=" + "9" * 10_000],
         "--define n_inputs: must be <= 4611686018427387904"),
        (["sample", "cartpole_orthogonal", "--seed", "-1"], "--seed: must be >= 0, got -1"),
        (["sample", "cartpole_orthogonal", "--seed", str(2**70)], "--seed: must be "),
        (["sample", "cartpole_orthogonal", "-n", "10000000000"], "--count: must be in [0, 100000]"),
        (["check", "no_such_grammar"], "`dtcc grammar list` names them"),
    ],
)
def test_hostile_options_are_one_line(args: list[str], expected: str, tmp_path: Path) -> None:
    ge = tmp_path / "ge.bnf"
    ge.write_text("<a> ::= x[<i>]\n<i> ::= GE_RANGE:n_inputs\n")
    done = _dtcc("grammar", *(arg.replace("{ge}", str(ge)) for arg in args))
    _one_error_line(done, expected)


def test_a_400_digit_constant_is_plain_text_to_the_grammar(tmp_path: Path) -> None:
    # What the IR makes of it is the IR's business; the grammar layer maps it verbatim.
    digits = "7" * 400
    path = tmp_path / "big.bnf"
    path.write_text(f"<a> ::= if x < {digits} then leaf else <a> | leaf\n")
    check = _dtcc("grammar", "check", str(path))
    assert check.returncode == 0 and "Traceback" not in check.stderr
    sample = _dtcc("grammar", "sample", str(path), "-n", "20", "--seed", "3")
    assert sample.returncode == 0, sample.stderr
    assert any(digits in line for line in sample.stdout.splitlines())


def test_grammar_list_names_every_shipped_grammar_with_its_description() -> None:
    # Item 17: the missing-grammar error points here.
    done = _dtcc("grammar", "list")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    shipped = sorted(p.stem for p in grammar_path("x").parent.glob("*.bnf"))
    assert [line.split()[0] for line in lines] == shipped
    for (name, summary), line in zip(shipped_grammars(), lines, strict=True):
        assert line.split(maxsplit=1) == [name, summary]
        assert "thesis Table" in summary  # the first line of the file's leading comment


def test_every_shipped_grammar_opens_with_a_comment() -> None:
    for path in grammar_path("x").parent.glob("*.bnf"):
        assert path.read_text(encoding="utf-8").startswith("# "), path.name


def test_stage_log_prints_plain_lines_while_a_check_is_slow() -> None:
    # Item 16 (grammar part): no terminal, so plain lines instead of silence.
    err = io.StringIO()
    with redirect_stderr(err), StageLog("grammar check", every=0.05, enabled=True) as log:
        log("parsing 1,000 characters")
        time.sleep(0.3)
        log("checking 3 rules")
        time.sleep(0.3)
    lines = err.getvalue().splitlines()
    assert lines[0].startswith("dtcc: grammar check: parsing 1,000 characters (")
    assert any(line.startswith("dtcc: grammar check: checking 3 rules (") for line in lines)
    assert lines[-1].startswith("dtcc: grammar check: done in ")
    assert all("\r" not in line and "\x1b" not in line for line in lines)


def test_stage_log_is_silent_when_quick_or_disabled() -> None:
    err = io.StringIO()
    with redirect_stderr(err):
        with StageLog("grammar check", every=5.0, enabled=True) as log:
            log("parsing")
        with StageLog("grammar check", every=0.01, enabled=False) as log:
            time.sleep(0.1)
    assert err.getvalue() == ""


def test_a_quick_check_writes_nothing_on_stderr() -> None:
    done = _dtcc("grammar", "check", "cartpole_oblique")
    assert done.returncode == 0 and done.stderr == ""
