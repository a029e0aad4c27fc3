"""The run directory never damages what is there (issue 10, items 2-6), for every run kind."""

import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from dtcc.errors import DtccError
from dtcc.run import RunDir
from tests.runs import LONG_RUN, final_state, tiny_cartpole


def _config(tmp_path: Path, out: Path, generations: int = 1, n_p: int = 4,
            workers: int = 1) -> Path:
    return tiny_cartpole(tmp_path / f"{out.name}.toml", out, n_p=n_p, generations=generations,
                         workers=workers)


def _dtcc(*args: str, **kwargs: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "dtcc.cli", *args], capture_output=True,
                          text=True, timeout=300, **kwargs)  # type: ignore[call-overload]


def _one_line(result: subprocess.CompletedProcess[str], *fragments: str) -> str:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dtcc: error: "), result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def _start(config: Path, *extra: str) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-m", "dtcc.cli", "evolve", str(config), "--quiet",
                             *extra], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)


def _wait_for(path: Path, proc: subprocess.Popen[str]) -> None:
    deadline = time.monotonic() + 120
    while not path.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    assert path.exists(), "the run never wrote its first checkpoint"


def test_a_second_run_on_the_same_directory_fails_naming_the_first(tmp_path: Path) -> None:
    out = tmp_path / "run"
    first = _start(_config(tmp_path, out, generations=LONG_RUN, n_p=16))  # killed below
    try:
        _wait_for(out / "checkpoint.json", first)
        second = _dtcc("evolve", str(_config(tmp_path, tmp_path / "run", generations=1)),
                       "--resume", "--quiet")
        line = _one_line(second, "in use by another dtcc run", f"pid {first.pid}")
        assert "evolve" in line
    finally:
        first.kill()
        first.wait()
    # The kernel dropped the dead run's lock: its marker no longer blocks anyone.
    assert RunDir(out).open("discrete", "", "x", resume=False, force=True) is None


def test_a_directory_with_the_users_files_is_refused_unless_forced(tmp_path: Path) -> None:
    out = tmp_path / "mine"
    out.mkdir()
    mine = {"config.toml": "my own config\n", "policy.py": "print('mine')\n",
            "log.csv": "a,b\n1,2\n"}
    for name, text in mine.items():
        (out / name).write_text(text)
    config = _config(tmp_path, out)
    _one_line(_dtcc("evolve", str(config)), "not empty and not a dtcc run", "--force")
    assert {p.name: p.read_text() for p in out.iterdir()} == mine
    assert _dtcc("evolve", str(config), "--quiet", "--force").returncode == 0
    assert (out / "best.policy.json").exists()


def test_artefacts_honour_the_umask(tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = _dtcc("evolve", str(_config(tmp_path, out)), "--quiet",
                   preexec_fn=lambda: os.umask(0o022))
    assert result.returncode == 0, result.stderr
    for name in ("config.toml", "log.csv", "checkpoint.json", "best.policy.json", "policy.md",
                 "policy.c", "fitness.png"):
        assert (out / name).stat().st_mode & 0o777 == 0o644, name


def test_resume_rewrites_a_log_cut_short_and_removes_stray_temporaries(tmp_path: Path) -> None:
    out = tmp_path / "run"
    config = _config(tmp_path, out, generations=2)
    assert _dtcc("evolve", str(config), "--quiet").returncode == 0
    whole = (out / "log.csv").read_text()
    # As if SIGKILLed between the last checkpoint and its log.csv, mid-write.
    (out / "log.csv").write_text("\n".join(whole.splitlines()[:-1]) + "\n")
    (out / ".log.csv.k1a2b3.tmp").write_text("generation,be")
    assert _dtcc("evolve", str(config), "--quiet", "--resume").returncode == 0
    assert (out / "log.csv").read_text() == whole
    assert not list(out.glob(".*.tmp"))


def _children(pid: int) -> list[int]:
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        found.extend(int(c) for c in text)
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split()[2]
    except FileNotFoundError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
def test_workers_exit_when_their_parent_is_killed(tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = _start(_config(tmp_path, out, generations=LONG_RUN, n_p=32, workers=2))
    _wait_for(out / "checkpoint.json", proc)
    workers = _children(proc.pid)
    assert workers, "no worker processes were started"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 10
    while any(_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(w) for w in workers)


def test_an_out_with_a_newline_writes_a_valid_config(tmp_path: Path) -> None:
    out = tmp_path / "two\nlines"
    config = _config(tmp_path, tmp_path / "x")
    result = _dtcc("evolve", str(config), "--out", str(out), "--quiet")
    assert result.returncode == 0, result.stderr
    recorded = tomllib.loads((out / "config.toml").read_text())
    assert recorded["run"]["out"] == str(out)


def test_a_forged_checkpoint_generation_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "run"
    config = _config(tmp_path, out)
    assert _dtcc("evolve", str(config), "--quiet").returncode == 0
    data = json.loads((out / "checkpoint.json").read_text())
    data["state"]["ge"]["generation"] = 10**6
    (out / "checkpoint.json").write_text(json.dumps(data))
    _one_line(_dtcc("evolve", str(config), "--resume", "--generations", "3"), "corrupted")


def test_open_refuses_an_existing_run_without_resume(tmp_path: Path) -> None:
    run = RunDir(tmp_path)
    assert run.open("discrete", "a = 1\n", "f", resume=False) is None
    run.save({"x": 1}, [{"generation": 0, "seconds": 0.5}])
    run.close()
    with pytest.raises(DtccError, match="already holds a run"):
        RunDir(tmp_path).open("discrete", "a = 1\n", "f", resume=False)
    with pytest.raises(DtccError, match="different configuration"):
        RunDir(tmp_path).open("discrete", "a = 1\n", "g", resume=True)
    with pytest.raises(DtccError, match="holds a 'discrete' run"):
        RunDir(tmp_path).open("tabular", "a = 1\n", "f", resume=True)
    saved = RunDir(tmp_path).open("discrete", "a = 1\n", "f", resume=True)
    assert saved is not None and saved.state == {"x": 1} and saved.rows[0]["seconds"] == 0.5


def _rows(n: int) -> list[dict[str, float]]:
    return [{"generation": g, "best": g / 3, "seconds": 0.1 * g} for g in range(n)]


def _saved_rows(path: Path) -> list[dict[str, object]]:
    saved = RunDir(path).open("discrete", "a = 1\n", "f", resume=True)
    assert saved is not None
    return saved.rows


def test_a_checkpoint_writes_only_the_rows_since_the_last_one(tmp_path: Path) -> None:
    run = RunDir(tmp_path)
    run.open("discrete", "a = 1\n", "f", resume=False)
    sizes = []
    for n in (1, 2, 50, 51, 2000):
        run.save({"x": 1}, _rows(n))
        sizes.append(run.checkpoint.stat().st_size)
        assert len(run.rows.read_text().splitlines()) == n
        assert len(run.log.read_text().splitlines()) == n + 1  # and the header
    run.close()
    assert max(sizes) - min(sizes) <= 3  # the row count's digits: no log inside
    assert json.loads(run.checkpoint.read_text())["log_rows"] == 2000
    assert _saved_rows(tmp_path) == _rows(2000)


def test_rows_no_checkpoint_counted_are_dropped_on_resume(tmp_path: Path) -> None:
    run = RunDir(tmp_path)
    run.open("discrete", "a = 1\n", "f", resume=False)
    run.save({"x": 1}, _rows(3))
    run.close()
    with run.rows.open("a") as handle:  # killed after the log's append, before the checkpoint
        handle.write('{"generation":3,"best":1.0,"seconds":0.3}\n{"generation":4,"be')
    assert _saved_rows(tmp_path) == _rows(3)
    assert run.rows.read_text().count("\n") == 3 and "generation\":3" not in run.rows.read_text()
    assert len(run.log.read_text().splitlines()) == 4


def test_a_log_shorter_than_its_checkpoint_is_one_clear_error(tmp_path: Path) -> None:
    run = RunDir(tmp_path)
    run.open("discrete", "a = 1\n", "f", resume=False)
    run.save({"x": 1}, _rows(3))
    run.close()
    run.rows.write_text("\n".join(run.rows.read_text().splitlines()[:2]) + "\n")
    with pytest.raises(DtccError, match="fewer rows than the 3"):
        RunDir(tmp_path).open("discrete", "a = 1\n", "f", resume=True)


@pytest.mark.e2e
def test_a_checkpoint_with_its_log_inside_still_resumes_exactly(tmp_path: Path) -> None:
    whole, part = tmp_path / "whole", tmp_path / "part"
    assert _dtcc("evolve", str(_config(tmp_path, whole, generations=3)), "--quiet"
                 ).returncode == 0
    assert _dtcc("evolve", str(_config(tmp_path, part, generations=1)), "--quiet"
                 ).returncode == 0
    data = json.loads((part / "checkpoint.json").read_text())
    rows = [json.loads(line) for line in (part / "log.jsonl").read_text().splitlines()]
    del data["log_rows"]
    (part / "checkpoint.json").write_text(json.dumps({**data, "format": "dtcc.checkpoint/2",
                                                      "log": rows}))
    (part / "log.jsonl").unlink()  # dtcc before the appended log wrote none
    assert _dtcc("evolve", str(_config(tmp_path, part, generations=3)), "--resume", "--quiet"
                 ).returncode == 0
    assert final_state(whole) == final_state(part)


def test_every_optimiser_fits_the_search_seam() -> None:
    from dtcc.ge import GEParams, GrammaticalEvolution
    from dtcc.kinds.continuous import UMDA, CoevoParams
    from dtcc.kinds.tabular.config import SearchSettings
    from dtcc.kinds.tabular.search import TableSearch
    from dtcc.run.search import Search

    for search in (GrammaticalEvolution(GEParams()), UMDA(CoevoParams(), ((-1.0, 1.0),)),
                   TableSearch(SearchSettings(), multi=False)):
        assert isinstance(search, Search)
