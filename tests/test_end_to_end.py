"""A policy evolved by ``examples/quick/cartpole.toml``, compiled with ``dtcc compile``.

The fixture ``tests/data/quick_cartpole.policy.json`` is the ``best.policy.json`` of
``dtcc evolve examples/quick/cartpole.toml --seed 2``. The emitted Python runs in a
subprocess with only the standard library (``python -I -S``) and drives the real
CartPole-v1 through a pipe; the emitted C, built with gcc, must choose the same action on
every observation of those episodes; the rule sheet must carry the rules and scores.
"""

import subprocess
import sys
from pathlib import Path

import gymnasium
import pytest

from dtcc.cli import main
from tests.emit.harness import run_c

FIXTURE = Path(__file__).parent / "data" / "quick_cartpole.policy.json"

STEPPER = """
import runpy, sys
act = runpy.run_path("policy.py")["act"]
for line in sys.stdin:
    print(act([float.fromhex(v) for v in line.split()]), flush=True)
"""


def _drive(module_dir: Path, episodes: int) -> tuple[list[float], list[tuple[float, ...]],
                                                      list[str]]:
    proc = subprocess.Popen([sys.executable, "-I", "-S", "-c", STEPPER], cwd=module_dir,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert proc.stdin is not None and proc.stdout is not None
    env = gymnasium.make("CartPole-v1")
    returns, seen, actions = [], [], []
    try:
        for episode in range(episodes):
            obs, _ = env.reset(seed=10_000 + episode)
            total, done = 0.0, False
            while not done:
                row = tuple(float(v) for v in obs)
                proc.stdin.write(" ".join(v.hex() for v in row) + "\n")
                proc.stdin.flush()
                action = int(proc.stdout.readline())
                seen.append(row)
                actions.append(str(action))
                obs, reward, terminated, truncated, _ = env.step(action)
                total += float(reward)
                done = terminated or truncated
            returns.append(total)
    finally:
        proc.stdin.close()
        proc.wait(timeout=30)
        env.close()
    return returns, seen, actions


@pytest.mark.e2e
@pytest.mark.c_lang
def test_compiled_quick_cartpole_policy_balances_the_pole(tmp_path: Path) -> None:
    for target in ("python", "c", "markdown"):
        assert main(["compile", str(FIXTURE), "--target", target, "--out-dir",
                     str(tmp_path)]) == 0
    assert {p.name for p in tmp_path.iterdir()} == {"policy.py", "policy.h", "policy.c",
                                                    "policy.md"}
    returns, seen, actions = _drive(tmp_path, episodes=20)
    assert sum(returns) / len(returns) >= 475, returns

    from dtcc.policy import load

    c_actions = run_c(load(FIXTURE), seen)
    assert c_actions == actions

    sheet = (tmp_path / "policy.md").read_text()
    assert "# Rule sheet: CartPole-v1" in sheet
    assert "IF pole angle θ" in sheet and "THEN **push" in sheet
    assert "```mermaid" in sheet
