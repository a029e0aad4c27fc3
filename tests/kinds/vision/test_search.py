"""CMA-ES state as replayable data, and DBSCAN representatives."""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.errors import DtccError
from dtcc.ir.nodes import Action, Compare, Const, Leaf, Split, Var
from dtcc.kinds.vision.behaviour import representatives, tree_behaviour, vision_behaviour
from dtcc.kinds.vision.cmaes import CMASettings, KernelCMA
from tests.kinds.vision.helpers import random_stage, recorded


def _rng(g: int) -> np.random.Generator:
    return np.random.default_rng([11, g])


def _run(search: KernelCMA, start: int, stop: int) -> None:
    for g in range(start, stop):
        genomes = search.ask(_rng(g))
        assert genomes.shape == (8, 30)
        search.tell([-float(np.sum((x - 0.3) ** 2)) for x in genomes])


def test_cmaes_resumed_from_its_json_state_equals_the_uninterrupted_one() -> None:
    whole = KernelCMA(30, lam=8, sigma=0.1)
    _run(whole, 0, 6)
    part = KernelCMA(30, lam=8, sigma=0.1)
    _run(part, 0, 3)
    import json

    resumed = KernelCMA.from_state(CMASettings(30, 8, 0.1, _rng),
                                   json.loads(json.dumps(part.state())))
    _run(resumed, 3, 6)
    assert np.array_equal(resumed.es.mean, whole.es.mean)
    assert resumed.es.sigma == whole.es.sigma
    assert np.array_equal(resumed.ask(_rng(6)), whole.ask(_rng(6)))


def test_cmaes_starts_at_mean_zero_with_the_given_sigma_and_improves() -> None:
    search = KernelCMA(30, lam=8, sigma=0.1)
    first = search.ask(_rng(0))
    assert abs(float(first.mean())) < 0.05 and 0.05 < float(first.std()) < 0.2
    search.tell([0.0] * 8)
    _run(search, 1, 40)
    assert float(np.abs(search.es.mean - 0.3).max()) < 0.15


def test_both_searches_have_the_run_frameworks_search_shape() -> None:
    from dtcc.kinds.vision.gp import GPParams, TreeGP
    from dtcc.run import Search

    assert isinstance(KernelCMA(30, lam=8), Search) and isinstance(TreeGP(GPParams()), Search)


def test_a_tampered_cmaes_state_is_refused() -> None:
    search = KernelCMA(30, lam=8, sigma=0.1)
    _run(search, 0, 2)
    state = search.state()
    state["told"][1] = state["told"][1][::-1]  # another ranking: another update
    with pytest.raises(DtccError, match="replay"):
        KernelCMA.from_state(CMASettings(30, 8, 0.1, _rng), state)
    with pytest.raises(DtccError, match="CMA-ES state"):
        KernelCMA.from_state(CMASettings(30, 8, 0.1, _rng), {"told": 3})


def test_representatives_are_the_most_central_member_and_noise_stays_alone() -> None:
    points = np.array([[0.0], [1.0], [2.0], [10.0], [30.0], [31.0]])
    reps = representatives(points, eps=1.5, min_samples=2)
    assert reps == [1, 1, 1, 3, 4, 4]  # cluster {0,1,2} -> 1; 10 is noise; tie -> first
    assert representatives(points, eps=0.1, min_samples=2) == list(range(6))


def test_behaviours_of_identical_individuals_cluster_together() -> None:
    frames = list(recorded("PongNoFrameskip-v4", 60)[::3])
    a, b = random_stage(1), random_stage(2)
    vis = np.stack([vision_behaviour(s, frames) for s in (a, a, b)])
    assert vis.shape == (3, 4 * len(frames))
    reps = representatives(vis, eps=1e-6, min_samples=2)
    assert reps[0] == reps[1] and reps[2] == 2
    tree = Split(Compare("<", Var(0), Const(40.0)), Leaf(0, Action(2)), Leaf(1, Action(3)))
    other = Split(Compare("<", Var(0), Const(41.0)), Leaf(0, Action(2)), Leaf(1, Action(3)))
    samples = np.arange(0, 92, dtype=np.int64).reshape(-1, 1).repeat(4, axis=1)
    one = tree_behaviour(tree, samples, 4)
    two = tree_behaviour(other, samples, 4)
    assert one.shape == (92 * 4,) and one.sum() == 92
    assert np.sqrt(((one - two) ** 2).sum()) == pytest.approx(np.sqrt(2))  # one sample (40)
