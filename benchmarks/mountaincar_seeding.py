"""MountainCar-v0 (Table 3.7) under both training-seed settings: dtcc's fresh starts per
evaluation against the thesis code's fixed ones (issue 27, item 1).

    python benchmarks/mountaincar_seeding.py --setting fixed --write
    python benchmarks/mountaincar_seeding.py --setting fresh --seeds 0 1

``--setting`` picks ``[fitness]``'s seeding: ``fresh`` (the default: every evaluation its
own training starts and Q-learning stream), ``fixed`` (the thesis code: every evaluation
resets training episode i with the same seed, and draws the same Q-learning stream, so a
tree's fitness depends on the tree alone) or ``fixed_episodes`` (the starts fixed, the
Q-learning stream per evaluation). Each seed is a whole ``dtcc evolve`` of the config with
that setting written into a copy of it (``runs/mountaincar_seeding/<config>_<setting>.toml``),
run in ``runs/mountaincar_seeding/<config>_<setting>/s<seed>`` one at a time; a finished
seed is read back, an interrupted one resumes. The summary (every seed's row, mean ± std
over seeds, the thesis' figures) is saved after every seed as
``mountaincar_seeding_<config>_<setting>.json``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import full_scale
from results_io import add_write_flag, save

SETTINGS: dict[str, dict[str, str]] = {
    "fresh": {"episode_seeds": "fresh", "exploration_seeds": "fresh"},
    "fixed": {"episode_seeds": "fixed", "exploration_seeds": "fixed"},
    "fixed_episodes": {"episode_seeds": "fixed", "exploration_seeds": "fresh"},
}
ROOT = Path("runs/mountaincar_seeding")


def variant(config: Path, setting: str) -> Path:
    """A copy of ``config`` whose ``[fitness]`` table states ``setting``'s seeding."""
    text = config.read_text()
    if "\n[fitness]\n" not in text or "episode_seeds" in text:
        raise SystemExit(f"{config}: expected a [fitness] table without seeding keys")
    lines = "".join(f'{k} = "{v}"\n' for k, v in SETTINGS[setting].items())
    path = ROOT / f"{config.stem}_{setting}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text.replace("\n[fitness]\n", f"\n[fitness]\n{lines}", 1))
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setting", choices=sorted(SETTINGS), required=True)
    parser.add_argument("--config", type=Path,
                        default=Path("examples/mountaincar_orthogonal.toml"))
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    add_write_flag(parser)
    args = parser.parse_args()
    copy = variant(args.config, args.setting)
    full_scale.ROOT = ROOT  # runs/mountaincar_seeding/<copy's stem>/s<seed>
    rows: list[dict[str, Any]] = []
    name = f"mountaincar_seeding_{args.config.stem}_{args.setting}.json"
    for seed in args.seeds:  # one at a time: the machine's two cores are shared
        rows.append(full_scale.run_seed(copy, seed))
        summary = full_scale.summarise(copy, rows)
        summary.update(config=str(args.config), setting=args.setting,
                       fitness=SETTINGS[args.setting], seeds_planned=args.seeds)
        save(name, summary, args.write)
        row = rows[-1]
        print(f"seed {seed}: train {row['train_mean']:.2f}  test {row['test_mean']:.2f}  "
              f"solved {row['solved']}  M {row['M_simplified']}  {row['seconds']:.0f} s",
              flush=True)
    test = summary["test_mean_over_seeds"]
    print(f"{args.setting}: test {test[0]:.2f} ± {test[1]:.2f}, "
          f"{summary['runs_solved']}/{len(rows)} solved; thesis {summary['thesis']}")


if __name__ == "__main__":
    main()
