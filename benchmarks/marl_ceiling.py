"""What a tree of the Battlefield grammar can do, against what the search finds.

    python benchmarks/marl_ceiling.py --write

Three blue teams on the same 100 unseen test episodes (``dtcc test``'s stream, seed 0,
Table 6.3's 500 cycles), red uniformly random as always: dtcc's hand-written rule of 17
splits in Table 6.4's grammar (``dtcc.kinds.team.reference``) with its actions fixed; the
same structure with its leaves learned by one fitness evaluation's IQL (400 episodes, the
thesis' ε schedule and 1/v rate; one per ``--seeds`` value); and a random team. Beside
them, the quick run's tested teams from ``marl_quick.json``. If the learned structure
fights and the evolved teams do not, what limits chapter 6 here is the search for the
structure, not the leaves' learning.
"""

from __future__ import annotations

import argparse
import json
import time

from results_io import TRACKED, add_write_flag, save

from dtcc.kinds.team.reference import learned_team, rule_team
from dtcc.kinds.team.testing import test_random, test_team

CYCLES, TRAIN_EPISODES, TEST_EPISODES = 500, 400, 100


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    add_write_flag(parser)
    args = parser.parse_args()
    fixed = rule_team(CYCLES)
    learned = []
    for seed in args.seeds:
        start = time.process_time()
        team, train_kills = learned_team(CYCLES, TRAIN_EPISODES, seed)
        seconds = time.process_time() - start
        figures, _ = test_team(team, TEST_EPISODES, 0)
        learned.append({"train_seed": seed, "train_kills_mean": train_kills,
                        "train_cpu_seconds": round(seconds, 2), "test": figures})
        print(json.dumps({"learned_seed": seed, "test_kills": figures["kills_mean"]}),
              flush=True)
    quick = json.loads((TRACKED / "marl_quick.json").read_text())
    data = {"test_seed": 0, "test_episodes": TEST_EPISODES, "max_cycles": CYCLES,
            "rule_fixed": test_team(fixed, TEST_EPISODES, 0)[0],
            "rule_learned": learned,
            "random": test_random(fixed, TEST_EPISODES, 0),
            "quick_evolved_kills_mean": quick["kills_mean_per_seed"]}
    save("marl_ceiling.json", data, args.write)
    kills = ", ".join(f"{r['test']['kills_mean']:.2f}" for r in learned)
    print(f"rule_fixed={data['rule_fixed']['kills_mean']:.2f} rule_learned={kills} "
          f"random={data['random']['kills_mean']:.2f}")


if __name__ == "__main__":
    main()
