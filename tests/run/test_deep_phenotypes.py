"""A phenotype deeper than dtcc.ir.limits is an invalid individual, not the end of a run."""

from __future__ import annotations

from pathlib import Path

import pytest

from dtcc.cli import main
from dtcc.ir.limits import MAX_SPLIT_DEPTH

CONFIG = """
[task]
env = "CartPole-v1"
[grammar]
path = "{grammar}"
[ge]
n_p = 10
genotype_length = 400
[fitness]
episodes = 1
[test]
episodes = 1
[run]
generations = 2
out = "{out}"
"""


def _chain_grammar(path: Path, depth: int) -> None:
    """A tree is either one split or a chain of exactly ``depth`` splits."""
    rules = ["<r0> ::= if x[2] < 0 then leaf else leaf | <r1>"]
    rules += [f"<r{i}> ::= if x[0] < 0 then <r{i + 1}> else leaf" for i in range(1, depth)]
    rules.append(f"<r{depth}> ::= leaf")
    path.write_text("\n".join(rules) + "\n")


@pytest.mark.e2e
def test_too_deep_trees_score_invalid_and_the_run_finishes(tmp_path: Path) -> None:
    grammar = tmp_path / "chain.bnf"
    _chain_grammar(grammar, MAX_SPLIT_DEPTH + 50)
    config = tmp_path / "deep.toml"
    config.write_text(CONFIG.format(grammar=grammar, out=tmp_path / "run"))
    assert main(["evolve", str(config), "--quiet"]) == 0
    assert (tmp_path / "run" / "best.policy.json").exists()
    rows = (tmp_path / "run" / "log.csv").read_text().splitlines()[1:]
    shares = [float(row.split(",")[4]) for row in rows]
    assert all(0 < share < 1 for share in shares), shares  # some deep, some shallow
