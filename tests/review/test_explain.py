"""``explain``: the path in the rule sheet's words and exact one-input counterfactuals."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.emit import resolve
from dtcc.ir.execute import act
from dtcc.policy import load
from dtcc.review.explain import explain

CARTPOLE = Path(__file__).parents[1] / "data" / "quick_cartpole.policy.json"
OBS = (0.1, 0.0, 0.02, -0.5)


def test_path_words_and_counterfactuals_flip_exactly() -> None:
    policy = load(CARTPOLE)
    program = resolve(policy)
    result = explain(policy, OBS)
    assert result.answer == policy.program.outputs.names[int(act(program, OBS))]  # type: ignore[arg-type]
    assert result.path and all(r.words for r in result.path)
    assert "pole angle θ" in result.path[0].words
    names = [s.name for s in program.inputs]
    for reason in result.path:
        for flip in reason.counterfactuals:
            i = names.index(flip.input)
            moved = list(OBS)
            moved[i] = flip.value
            assert flip.answer == program.outputs.names[int(act(program, moved))]  # type: ignore[arg-type]
            # The nearest flipping double: one ulp back towards the observation does not flip.
            back = math.nextafter(flip.value, OBS[i])
            assert back == OBS[i] or _holds(reason.test, names, i, back) == reason.holds
            assert _holds(reason.test, names, i, flip.value) != reason.holds


def _holds(text: str, names: list[str], index: int, value: float) -> bool:
    from dtcc.ir.interpret import test
    from dtcc.ir.parse import parse
    from dtcc.ir.program import Signature

    tree = parse(f"if {text} then action(0) else action(1)", Signature(tuple(names), "discrete", 2))
    obs = list(OBS)
    obs[index] = value
    return test(tree.test, obs)  # type: ignore[union-attr]


def test_the_omega_counterfactual_reads_like_the_rule_sheet() -> None:
    policy = load(CARTPOLE)
    words = [f.words for r in explain(policy, OBS).path for f in r.counterfactuals]
    assert any("pole angular velocity ω moved up to −0.346 rad/s" in w and "push_right" in w
               for w in words), words


def test_cli_text_json_and_errors(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["explain", str(CARTPOLE), *map(str, OBS)]) == 0
    assert "answer:" in capsys.readouterr().out
    assert main(["explain", str(CARTPOLE), *map(str, OBS), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["observation"] == list(OBS) and data["path"]
    assert main(["explain", str(CARTPOLE), "0.1", "0.2"]) == 2
