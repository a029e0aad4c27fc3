"""UMDA_c^G: sampling (raw as in the thesis, or clipped), maximum-likelihood re-estimation,
JSON state."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dtcc.errors import ConfigError, DtccError
from dtcc.kinds.continuous import UMDA, CoevoParams
from dtcc.kinds.continuous.umda import UMDASettings

BOUNDS = ((-1.0, 1.0), (0.0, 2.0))
PARAMS = CoevoParams(n_actions=3, population=50, selection=5)
SETTINGS = UMDASettings(PARAMS, BOUNDS)
CLIPPED = CoevoParams(n_actions=3, population=50, selection=5, clip=True)


def _rng(g: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(9, spawn_key=(3, g)))


def test_ask_with_clip_samples_clipped_sets_of_the_right_shape() -> None:
    umda = UMDA(CLIPPED, BOUNDS)
    sets = umda.ask(_rng(0))
    assert len(sets) == 50 and all(len(s) == 3 and all(len(r) == 2 for r in s) for s in sets)
    values = np.array(sets)
    assert values[..., 0].min() == -1.0 and values[..., 0].max() == 1.0  # N(0,1) gets clipped
    assert values[..., 1].min() == 0.0 and values[..., 1].max() <= 2.0
    assert all(isinstance(v, float) for v in np.ravel(sets).tolist())


def test_thesis_default_samples_and_re_estimates_raw_values() -> None:
    assert CoevoParams().clip is False
    raw, clipped = UMDA(PARAMS, BOUNDS), UMDA(CLIPPED, BOUNDS)
    sets, cut = np.array(raw.ask(_rng(0))), np.array(clipped.ask(_rng(0)))
    assert sets[..., 0].min() < -1.0 and sets[..., 1].min() < 0.0  # N(0, 1) left as drawn
    assert np.array_equal(np.clip(sets, (-1.0, 0.0), (1.0, 2.0)), cut)  # same draws
    fitness = [-float(s[0][1]) for s in sets]  # prefers a low component 1 in slot 0
    raw.tell(fitness)
    clipped.tell(fitness)
    best = np.argsort(-np.array(fitness), kind="stable")[:5]
    assert np.array_equal(raw.mean, sets[best].mean(axis=0))
    assert np.array_equal(raw.std, sets[best].std(axis=0))
    # The clipped variant estimates from the bound: all five best sit at 0.0 there.
    assert clipped.mean[0][1] == 0.0 and clipped.std[0][1] == 0.0
    assert raw.mean[0][1] < -1.0 and raw.std[0][1] > 0.0


def test_tell_estimates_mean_and_std_of_the_best_k() -> None:
    umda = UMDA(PARAMS, BOUNDS)
    sets = np.array(umda.ask(_rng(0)))
    fitness = [-abs(s[0][0] - 0.5) for s in sets]  # prefers slot 0, component 0 near 0.5
    umda.tell(fitness)
    best = sets[np.argsort(-np.array(fitness), kind="stable")[:5]]
    assert np.array_equal(umda.mean, best.mean(axis=0))
    assert np.array_equal(umda.std, best.std(axis=0))  # 1/k, not 1/(k-1)
    assert abs(umda.mean[0][0] - 0.5) < 0.2 and umda.std[0][0] < 0.2


def test_the_search_converges_on_a_separable_target() -> None:
    umda = UMDA(CoevoParams(n_actions=2, population=40, selection=8), BOUNDS)
    target = np.array([[0.3, 1.5], [-0.7, 0.2]])
    for g in range(30):
        sets = np.array(umda.ask(_rng(g)))
        umda.tell([-float(np.sum((s - target) ** 2)) for s in sets])
    assert np.allclose(umda.mean, target, atol=0.05)
    assert len(umda.history) == 30 and umda.generation == 30


def test_state_round_trips_through_json_and_resumes_identically() -> None:
    whole = UMDA(PARAMS, BOUNDS)
    part = UMDA(PARAMS, BOUNDS)
    for g in range(3):
        for umda in (whole, part):
            sets = umda.ask(_rng(g))
            umda.tell([sum(r[1] for r in s) for s in sets])
    resumed = UMDA.from_state(SETTINGS, json.loads(json.dumps(part.state())))
    assert resumed.state() == whole.state()
    assert resumed.ask(_rng(3)) == whole.ask(_rng(3))


def test_protocol_errors_and_bad_state() -> None:
    umda = UMDA(PARAMS, BOUNDS)
    with pytest.raises(DtccError, match="without ask"):
        umda.tell([0.0] * 50)
    umda.ask(_rng(0))
    with pytest.raises(DtccError, match="twice"):
        umda.ask(_rng(0))
    with pytest.raises(DtccError, match="between generations"):
        umda.state()
    with pytest.raises(DtccError, match="50 finite"):
        umda.tell([0.0] * 49)
    with pytest.raises(DtccError, match="does not fit"):
        UMDA.from_state(UMDASettings(CoevoParams(n_actions=4), tuple(BOUNDS)),
                        UMDA(PARAMS, BOUNDS).state())
    with pytest.raises(DtccError, match="corrupted"):
        UMDA.from_state(SETTINGS, {"format": "dtcc.umda/1"})


def test_params_are_validated() -> None:
    with pytest.raises(ConfigError, match="coevo.selection"):
        CoevoParams(population=5, selection=6)
    with pytest.raises(ConfigError, match="coevo.n_pairs"):
        CoevoParams(n_pairs=0)
    with pytest.raises(ConfigError, match="coevo.init_std"):
        CoevoParams(init_std=-1.0)
    with pytest.raises(ConfigError, match="coevo.clip"):
        CoevoParams(clip=1)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="coevo.n_actions"):
        CoevoParams(n_actions=True)
    assert (CoevoParams().population, CoevoParams().selection, CoevoParams().n_actions) == (
        100, 10, 8)  # Table 4.2
