"""End to end on the breast-cancer example at a short budget: files, determinism, resume,
the held-out fold, ``score_policy``, and compiled C equal to the interpreter on every row."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dtcc.emit import resolve
from dtcc.errors import ConfigError, DtccError
from dtcc.ir.execute import act
from dtcc.kinds.tabular import evolve_tabular, load_tabular_config, score_policy
from dtcc.kinds.tabular.config import from_dict
from dtcc.kinds.tabular.data import read_csv
from dtcc.kinds.tabular.problem import prepare
from dtcc.policy import load
from tests.emit.harness import canonical, first_difference, run_c, run_python

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
BREAST = EXAMPLES / "tabular_breast_cancer.toml"
SHORT = {"n_p": 40, "generations": 4}


def same_policy(a: Path, b: Path) -> bool:
    """Byte-identical policy files (the grammar is named relative to the run directory)."""
    return a.read_text() == b.read_text()


def config(**search: Any) -> dict[str, Any]:
    """The breast-cancer example with a short budget, as parsed TOML data."""
    import tomllib

    data = tomllib.loads(BREAST.read_text(encoding="utf-8"))
    data["task"]["data"] = str(EXAMPLES / data["task"]["data"])
    settings = {**SHORT, **search}
    data.setdefault("run", {})["generations"] = settings.pop("generations")
    data["search"].update(settings)
    return data


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bc") / "run"
    evolve_tabular(config(), out)
    return out


def test_run_directory_holds_every_artefact(run: Path) -> None:
    for name in ("config.toml", "grammar.bnf", "log.csv", "checkpoint.json", "best.policy.json",
                 "simplified.policy.json", "metrics.json", "pareto.png", "leaves.png",
                 "policy.py", "policy.h", "policy.c", "policy.md", "front/front_00.policy.json"):
        assert (run / name).is_file(), name
    log = (run / "log.csv").read_text().splitlines()
    assert log[0].startswith("generation,best_accuracy,mean_accuracy,best_M,mean_M")
    assert len(log) == 1 + 1 + SHORT["generations"]
    assert "int policy_predict(const double x[POLICY_N_INPUTS])" in (run / "policy.h").read_text()
    assert load_tabular_config(run / "config.toml").task.kind == "tabular"


def test_best_is_chosen_by_the_named_objective(run: Path) -> None:
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["select"] == "accuracy"
    front = metrics["front"]
    assert front[0]["train"]["accuracy"] == max(f["train"]["accuracy"] for f in front)
    assert metrics["best"]["train"]["accuracy"] == min(metrics["best"]["train_folds"]["accuracy"])
    best = load(run / "best.policy.json")
    assert best.metrics["test_mean"] == metrics["best"]["test_table"]["accuracy"]
    assert best.program.task_kind == "tabular" and best.program.task_id == "breast_cancer:target"
    assert [sum(s.visits) for s in best.leaves.values()] and sum(
        sum(s.visits) for s in best.leaves.values()) == metrics["train_rows"]


def test_test_fold_is_never_in_the_training_folds() -> None:
    prepared = prepare(from_dict(config()))
    train = set(prepared.train.rows.tolist())
    assert not train & set(prepared.test.rows.tolist())
    assert len(train) + prepared.test.rows.size == prepared.table.rows
    for spec, column in zip(prepared.task.inputs, prepared.table.x[prepared.train.rows].T,
                            strict=True):
        assert (spec.low, spec.high) == (column.min(), column.max())  # training range only


def test_same_seed_same_run_whatever_the_workers(run: Path, tmp_path: Path) -> None:
    evolve_tabular(config(), tmp_path / "again", workers=2)
    for name in ("policy.c", "grammar.bnf", "policy.md"):
        assert (tmp_path / "again" / name).read_text() == (run / name).read_text()
    states = [json.loads((d / "checkpoint.json").read_text())["state"]["search"]
              for d in (tmp_path / "again", run)]
    assert states[0] == states[1]
    assert same_policy(tmp_path / "again" / "best.policy.json", run / "best.policy.json")


def test_resume_equals_an_uninterrupted_run(run: Path, tmp_path: Path) -> None:
    out = tmp_path / "resumed"
    evolve_tabular(config(), out, generations=2)
    # Resume from the run's own resolved config.toml, as ``dtcc evolve --resume`` would.
    evolve_tabular(out / "config.toml", out, resume=True, generations=SHORT["generations"])
    state = json.loads((out / "checkpoint.json").read_text())["state"]["search"]
    assert state == json.loads((run / "checkpoint.json").read_text())["state"]["search"]
    assert same_policy(out / "best.policy.json", run / "best.policy.json")


def test_existing_run_is_not_clobbered(run: Path) -> None:
    with pytest.raises(DtccError, match="already holds a run"):
        evolve_tabular(config(), run)


def test_score_policy_reports_the_test_metrics(run: Path) -> None:
    policy = load(run / "simplified.policy.json")
    scores = score_policy(policy, EXAMPLES / "data" / "breast_cancer.csv")
    assert set(scores) == {"accuracy", "balanced_accuracy", "rows"}
    assert scores["rows"] == 569
    assert 0.5 < scores["accuracy"] <= 1.0 and 0.5 < scores["balanced_accuracy"] <= 1.0


@pytest.mark.c_lang
@pytest.mark.e2e
def test_compiled_code_equals_the_interpreter_on_every_row(run: Path) -> None:
    policy = load(run / "simplified.policy.json")
    table = read_csv(EXAMPLES / "data" / "breast_cancer.csv", "target")
    rows = [tuple(r) for r in table.x.tolist()]
    program = resolve(policy)
    want = [canonical(act(program, row)) for row in rows]
    assert first_difference(run_c(policy, rows), want, rows) is None
    assert first_difference(run_python(policy, rows), want, rows) is None


def test_config_errors_name_the_key(tmp_path: Path) -> None:
    bad = config()
    bad["fitness"]["select"] = "f1"
    with pytest.raises(ConfigError, match="fitness.select"):
        from_dict(bad)
    bad = config()
    bad["task"]["folds"] = 2
    with pytest.raises(ConfigError, match="task.folds"):
        from_dict(bad)
    bad = config()
    bad["search"]["bogus"] = 1
    with pytest.raises(ConfigError, match=r"search\.bogus.*unknown key"):
        from_dict(bad)
    with pytest.raises(ConfigError, match="task"):
        from_dict({"search": {}})


def test_regression_and_grouped_threshold_agreement(tmp_path: Path) -> None:
    """The thesis' setting in miniature: scores summed per exam, grouped folds, 2 objectives."""
    rng = np.random.default_rng(0)
    lines = ["a,b,exam,score"]
    for exam in range(30):
        for _ in range(4):
            a, b = rng.random(), rng.random()
            lines.append(f"{a!r},{b!r},e{exam},{3.0 * a + (b > 0.5):.3f}")
    (tmp_path / "t.csv").write_text("\n".join(lines) + "\n")
    data = {"task": {"data": str(tmp_path / "t.csv"), "target": "score", "problem": "regression",
                     "group_by": "exam", "features": ["a", "b"]},
            "search": {"n_p": 20}, "run": {"generations": 3},
            "objectives": [{"name": "mse", "metric": "mse"},
                           {"name": "risk", "metric": "agreement", "threshold": 8.0,
                            "sum_by": "exam"}]}
    out = evolve_tabular(data, tmp_path / "run")
    best = out.metrics["best"]
    assert math.isfinite(best["train"]["mse"]) and 0.0 <= best["train"]["risk"] <= 1.0
    prepared = prepare(from_dict(data))
    exams = np.array(prepared.table.groups)
    for fold in range(5):
        assert len(set(np.flatnonzero(prepared.fold_of_row == fold).tolist())) >= 1
        assert {exams[i] for i in np.flatnonzero(prepared.fold_of_row == fold)}.isdisjoint(
            {exams[i] for i in np.flatnonzero(prepared.fold_of_row != fold)})
    assert "double policy_predict(const double x[" in (tmp_path / "run" / "policy.h").read_text()


def _tabular_toml(tmp_path: Path, n_p: int = 40, generations: int = 4, out: str = "run"
                  ) -> Path:
    """The short breast-cancer config as a TOML file the CLI can run."""
    from dtcc.kinds.tabular.config import dump_toml

    data = config(n_p=n_p, generations=generations)
    data.setdefault("run", {})["out"] = str(tmp_path / out)
    path = tmp_path / f"{out}.toml"
    path.write_text(dump_toml(from_dict(data)))
    return path


@pytest.mark.e2e
def test_sigkill_then_resume_ends_identical(tmp_path: Path) -> None:
    from tests.runs import killed_and_resumed

    ref, res = killed_and_resumed(_tabular_toml, tmp_path, n_p=60, generations=30)
    assert ref["tree"] == res["tree"] and ref["metrics"] == res["metrics"]
