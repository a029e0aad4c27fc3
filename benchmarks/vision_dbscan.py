"""Choose DBSCAN's eps_0, gamma and min_samples for vision runs by measurement.

For each game: the behaviours of a generation-0 CMA-ES population (lambda 50, sigma 0.1) on
100 frames of the recorded random episode, and of 50 initial GP trees on 100 random
coordinate vectors, exactly as a run computes them; then the share of evaluations DBSCAN
would save for a grid of eps (min_samples 2) and the nearest-neighbour distance quantiles.
Writes ``vision_dbscan.json`` (``--write``: the tracked copy).

    python benchmarks/vision_dbscan.py
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from results_io import add_write_flag, save

from dtcc.kinds.vision.behaviour import representatives, tree_behaviour, vision_behaviour
from dtcc.kinds.vision.cmaes import KernelCMA
from dtcc.kinds.vision.config import from_dict
from dtcc.kinds.vision.gp import TreeGP
from dtcc.kinds.vision.run import gp_params, record_frames
from dtcc.kinds.vision.stage import VisionStage, quantise
from dtcc.run.seeds import generator

GAMES = ("PongNoFrameskip-v4", "BowlingNoFrameskip-v4", "BoxingNoFrameskip-v4")


def _nn(points: np.ndarray) -> np.ndarray:
    d = np.sqrt(((points[:, None, :] - points[None, :, :]) ** 2).sum(axis=2))
    np.fill_diagonal(d, np.inf)
    return d.min(axis=1)


def _saved(points: np.ndarray, eps: float) -> float:
    reps = representatives(points, eps, 2)
    return 1 - len(set(reps)) / len(reps)


def measure(game: str, seed: int = 0) -> dict[str, object]:
    config = from_dict({"task": {"kind": "vision", "env": game}, "run": {"seed": seed}})
    frames = record_frames(config)
    cma, gp = KernelCMA(150, 50, 0.1), TreeGP(gp_params(config))
    stages = [VisionStage(quantise(x, 2)) for x in cma.ask(generator(seed, "cma", 0))]
    trees = gp.ask(generator(seed, "gp", 0))
    samples = generator(seed, "behaviour_samples").integers(0, 92, size=(100, 4))
    n_actions = gp.params.n_actions
    vis = np.stack([vision_behaviour(s, frames) for s in stages])
    tre = np.stack([tree_behaviour(t, samples, n_actions) for t in trees])
    out: dict[str, object] = {"game": game}
    for name, points, grid in (("vision", vis, (50, 100, 150, 200, 400, 800)),
                               ("tree", tre, (1.5, 3.0, 4.5, 6.0, 9.0))):
        nn = _nn(points)
        out[name] = {"nn_quantiles": {q: float(np.quantile(nn, q / 100))
                                      for q in (10, 25, 40, 50, 75)},
                     "saved_share": {str(e): _saved(points, e) for e in grid}}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_write_flag(parser)
    args = parser.parse_args()
    start = time.time()
    rows = [measure(game) for game in GAMES]
    for row in rows:
        print(json.dumps(row))
    save("vision_dbscan.json", {"seconds": round(time.time() - start, 1), "games": rows},
         args.write)


if __name__ == "__main__":
    main()
