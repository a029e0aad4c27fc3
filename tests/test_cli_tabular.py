"""``dtcc evolve`` dispatches tabular configs; ``dtcc test --data`` scores on a table."""

import json
from pathlib import Path

import pytest

from dtcc.cli import main

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _config(tmp_path: Path) -> Path:
    text = (EXAMPLES / "tabular_iris.toml").read_text()
    text = text.replace('data = "data/iris.csv"', f'data = "{EXAMPLES / "data" / "iris.csv"}"')
    for key, small in (("n_p", 30), ("generations", 4)):
        lines = [f"{key} = {small}" if line.split("=")[0].strip() == key else line
                 for line in text.splitlines()]
        text = "\n".join(lines) + "\n"
    path = tmp_path / "iris.toml"
    path.write_text(text)
    return path


@pytest.mark.e2e
def test_tabular_evolve_then_test_with_data(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["evolve", str(_config(tmp_path)), "--out", str(out), "--quiet"]) == 0
    assert (out / "best.policy.json").exists() and (out / "policy.c").exists()
    capsys.readouterr()
    assert main(["test", str(out / "best.policy.json"), "--data",
                 str(EXAMPLES / "data" / "iris.csv"), "--json"]) == 0
    scores = json.loads(capsys.readouterr().out)
    assert scores["rows"] == 150
    assert 0.0 <= scores["balanced_accuracy"] <= 1.0 and scores["accuracy"] > 1 / 3
    assert main(["test", str(out / "best.policy.json")]) == 2
    assert "give --data FILE" in capsys.readouterr().err
