"""The ask/tell search: protocol, end-to-end improvement, determinism, checkpoints."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dtcc.errors import ConfigError
from dtcc.ge import STATE_FORMAT, Genotype, GEParams, GrammaticalEvolution

SMALL = GEParams(n_p=20, genotype_length=30, codon_max=1000, p_x=0.1, p_c=0.05)


def onemax(genotype: Genotype) -> float:
    """Toy fitness: number of odd codons (as the grammar sees them, codon % 2)."""
    return float(np.count_nonzero(genotype % 2))


def generators(seed: int, n: int) -> list[np.random.Generator]:
    """One generator per generation, spawned as the evolve loop will."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(n)]


def step(ge: GrammaticalEvolution, rng: np.random.Generator) -> None:
    ge.tell([onemax(g) for g in ge.ask(rng)])


def evolve(params: GEParams, seed: int, generations: int) -> GrammaticalEvolution:
    ge = GrammaticalEvolution(params)
    for rng in generators(seed, generations + 1):
        step(ge, rng)
    return ge


# --- protocol --------------------------------------------------------------------------------


def test_first_ask_is_the_initial_population_and_tell_sets_it() -> None:
    ge = GrammaticalEvolution(SMALL)
    asked = ge.ask(np.random.default_rng(0))
    assert len(asked) == 20 and all(g.shape == (30,) and g.dtype == np.int64 for g in asked)
    assert ge.awaiting_fitness
    ge.tell(list(range(20)))
    assert not ge.awaiting_fitness and ge.generation == 0
    assert np.array_equal(ge.population, np.stack(asked))
    assert ge.fitness.tolist() == list(range(20))
    genotype, fitness = ge.best()
    assert fitness == 19.0 and np.array_equal(genotype, asked[19])


def test_offspring_generation_advances_the_counters() -> None:
    ge = GrammaticalEvolution(SMALL)
    assert ge.next_rng_index == 0 and ge.pending() == []
    for g, rng in enumerate(generators(1, 4)):
        asked = ge.ask(rng)
        assert ge.next_rng_index == g  # the pending batch's generator
        assert all(np.array_equal(a, b) for a, b in zip(asked, ge.pending(), strict=True))
        ge.tell([onemax(x) for x in asked])
        assert ge.generation == g and ge.next_rng_index == g + 1 and ge.pending() == []
    assert ge.population.shape == (20, 30)


def test_ask_twice_and_tell_without_ask_are_errors() -> None:
    ge = GrammaticalEvolution(SMALL)
    with pytest.raises(RuntimeError, match="tell\\(\\) without ask\\(\\)"):
        ge.tell([0.0] * 20)
    ge.ask(np.random.default_rng(0))
    with pytest.raises(RuntimeError, match="ask\\(\\) called twice"):
        ge.ask(np.random.default_rng(0))


def test_nothing_to_show_before_the_first_tell() -> None:
    ge = GrammaticalEvolution(SMALL)
    for read in (lambda: ge.population, lambda: ge.fitness, ge.best):
        with pytest.raises(RuntimeError, match="ask\\(\\) then tell\\(\\)"):
            read()


@pytest.mark.parametrize("bad", [[0.0] * 19, [0.0] * 21, [float("nan")] + [0.0] * 19,
                                 [float("inf")] * 20, ["x"] * 20])
def test_tell_rejects_bad_fitness_and_stays_askable(bad: list[Any]) -> None:
    ge = GrammaticalEvolution(SMALL)
    ge.ask(np.random.default_rng(0))
    with pytest.raises(ValueError, match="20 finite numbers"):
        ge.tell(bad)
    ge.tell([0.0] * 20)  # the pending ask is still answerable
    assert ge.generation == 0


def test_exposed_arrays_are_read_only() -> None:
    ge = GrammaticalEvolution(SMALL)
    asked = ge.ask(np.random.default_rng(0))
    with pytest.raises(ValueError, match="read-only"):
        asked[0][0] = 1
    ge.tell([0.0] * 20)
    with pytest.raises(ValueError, match="read-only"):
        ge.population[0, 0] = 1
    with pytest.raises(ValueError, match="read-only"):
        ge.fitness[0] = 1.0


def test_best_is_first_seen_among_equals_and_survives_replacement() -> None:
    params = GEParams(n_p=4, genotype_length=5, p_c=1.0, replacement="generational")
    ge = GrammaticalEvolution(params)
    first = ge.ask(np.random.default_rng(0))
    ge.tell([1.0, 7.0, 7.0, 2.0])
    second = ge.ask(np.random.default_rng(1))
    ge.tell([7.0, 0.0, 0.0, 0.0])  # ties the best: first seen stays; population loses it
    genotype, fitness = ge.best()
    assert not np.array_equal(second[0], first[1])
    assert fitness == 7.0 and np.array_equal(genotype, first[1])
    assert ge.fitness.max() == 7.0 and ge.fitness.tolist() == [7.0, 0.0, 0.0, 0.0]


def test_elitism_keeps_the_best_under_generational_replacement() -> None:
    params = GEParams(n_p=6, genotype_length=4, codon_max=50, replacement="generational",
                      elitism=2)
    ge = GrammaticalEvolution(params)
    initial = ge.ask(np.random.default_rng(0))
    ge.tell([1.0, 9.0, 3.0, 8.0, 0.0, 2.0])
    offspring = ge.ask(np.random.default_rng(1))
    ge.tell([-1000.0] * 6)
    assert ge.fitness.tolist() == [-1000.0, 9.0, -1000.0, 8.0, -1000.0, -1000.0]
    assert np.array_equal(ge.population[1], initial[1])
    assert np.array_equal(ge.population[3], initial[3])
    assert np.array_equal(ge.population[0], offspring[0])


# --- search behaviour ------------------------------------------------------------------------


def test_onemax_best_improves_monotonically() -> None:
    ge = GrammaticalEvolution(SMALL)
    trace = []
    for rng in generators(2024, 41):
        step(ge, rng)
        trace.append(float(ge.fitness.max()))
        assert ge.best()[1] == max(trace)
    assert all(a <= b for a, b in zip(trace, trace[1:], strict=False))
    assert trace[-1] >= trace[0] + 5  # 40 generations of OneMax over 30 codons climb


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_p=st.integers(2, 9),
    length=st.integers(1, 6),
    codon_max=st.integers(2, 6),
    p_x=st.sampled_from([0.0, 0.5, 1.0]),
    p_m=st.sampled_from([0.0, 0.5, 1.0]),
    p_c=st.sampled_from([0.0, 0.3, 1.0]),
    tournament=st.integers(1, 3),
    elitism=st.integers(0, 2),
)
def test_parent_replacement_never_worsens_any_slot(
    seed: int, n_p: int, length: int, codon_max: int, p_x: float, p_m: float, p_c: float,
    tournament: int, elitism: int,
) -> None:
    params = GEParams(n_p=n_p, genotype_length=length, codon_max=codon_max, p_x=p_x, p_m=p_m,
                      p_c=p_c, tournament=min(tournament, n_p), elitism=min(elitism, n_p - 1))
    weights = np.random.default_rng(seed).integers(-2, 3, size=length)

    def fitness(g: Genotype) -> float:  # few distinct values: many ties
        return float(np.dot(weights, g % 2))

    ge = GrammaticalEvolution(params)
    previous, seen = None, -np.inf
    for rng in generators(seed, 6):
        told = [fitness(g) for g in ge.ask(rng)]
        ge.tell(told)
        current, seen = ge.fitness.copy(), max(seen, *told)
        assert current.tolist() == [fitness(g) for g in ge.population]  # rows keep fitness
        if previous is not None:
            assert np.all(current >= previous)
        # best() is the best ever told; an offspring whose parents were both elite is
        # discarded, so it can exceed the population's best.
        assert ge.best()[1] == seen >= current.max()
        assert fitness(ge.best()[0]) == seen
        previous = current


def test_same_seed_same_run_different_seed_different_run() -> None:
    a, b, c = evolve(SMALL, 7, 5), evolve(SMALL, 7, 5), evolve(SMALL, 8, 5)
    assert a.state() == b.state()
    assert not np.array_equal(a.population, c.population)


# --- checkpoints -----------------------------------------------------------------------------


def round_trip(ge: GrammaticalEvolution, params: GEParams) -> GrammaticalEvolution:
    return GrammaticalEvolution.from_state(params, json.loads(json.dumps(ge.state())))


def test_state_is_plain_json_with_the_documented_shape() -> None:
    ge = evolve(SMALL, 3, 2)
    state = ge.state()
    assert json.loads(json.dumps(state)) == state
    assert state["format"] == STATE_FORMAT and state["generation"] == 2
    assert len(state["population"]) == 20 and all(len(r) == 30 for r in state["population"])
    assert all(type(c) is int for r in state["population"] for c in r)
    assert all(type(f) is float for f in state["fitness"])
    assert set(state["best"]) == {"genotype", "fitness"} and state["pending"] is None
    ge.ask(np.random.default_rng(0))
    pending = ge.state()["pending"]
    assert len(pending["genotypes"]) == 20 and len(pending["parents"]) == 20


@pytest.mark.parametrize("params", [SMALL, GEParams(n_p=9, genotype_length=5, codon_max=7,
                                                      p_x=0.5, elitism=2,
                                                      replacement="generational")])
@pytest.mark.parametrize("stop", [0, 1, 4])
@pytest.mark.parametrize("mid_generation", [False, True])
def test_resumed_run_equals_uninterrupted_run(
    params: GEParams, stop: int, mid_generation: bool
) -> None:
    rngs, total = generators(99, 9), 9
    straight = GrammaticalEvolution(params)
    for rng in rngs:
        step(straight, rng)

    rngs = generators(99, 9)  # fresh generators, as a restarted process would make
    first = GrammaticalEvolution(params)
    for rng in rngs[: stop + 1]:
        step(first, rng)
    if mid_generation:
        first.ask(rngs[stop + 1])
    resumed = round_trip(first, params)  # the interrupted process is gone from here on
    del first
    assert resumed.awaiting_fitness == mid_generation
    if resumed.awaiting_fitness:
        resumed.tell([onemax(g) for g in resumed.pending()])
    assert resumed.next_rng_index == stop + 1 + mid_generation
    while resumed.next_rng_index < total:
        step(resumed, rngs[resumed.next_rng_index])
    assert resumed.state() == straight.state()
    assert resumed.generation == total - 1


def test_fresh_and_initial_pending_states_round_trip() -> None:
    ge = GrammaticalEvolution(SMALL)
    assert round_trip(ge, SMALL).state() == ge.state()
    asked = ge.ask(np.random.default_rng(5))
    back = round_trip(ge, SMALL)
    assert back.awaiting_fitness and back.next_rng_index == 0
    back.tell([onemax(g) for g in back.pending()])
    ge.tell([onemax(g) for g in asked])
    assert back.state() == ge.state()


def corrupt(**changes: Any) -> dict[str, Any]:
    state = evolve(SMALL, 4, 1).state()
    state.update(changes)
    return state


@pytest.mark.parametrize(
    ("state", "message"),
    [
        ({"format": STATE_FORMAT}, "missing key(s): best, fitness, generation"),
        (corrupt(format="dtcc.ge/0"), "expected 'dtcc.ge/1'"),
        (corrupt(generation=-1), "integer >= 0"),
        (corrupt(population=[[0] * 30] * 19), "has 19 rows, n_p is 20"),
        (corrupt(population=[[0] * 29] * 20), "29 codons, expected 30"),
        (corrupt(population=[[1000] * 30] * 20), "outside [0, 1000)"),
        (corrupt(fitness=[0.0] * 19), "20 finite numbers"),
        (corrupt(best=None), "must be {genotype, fitness}"),
        (corrupt(population=None, fitness=None, best=None), "generation > 0 but no population"),
        (corrupt(pending={"genotypes": [[0] * 30] * 20}), "must be {genotypes, parents}"),
        (corrupt(pending={"genotypes": [[0] * 30] * 20, "parents": None}), "missing for"),
        (corrupt(pending={"genotypes": [[0] * 30] * 20, "parents": [20] * 20}), "in [0, 20)"),
        (corrupt(population=None, fitness=None, best=None, generation=0,
                 pending={"genotypes": [[0] * 30] * 20, "parents": [0] * 20}), "without a pop"),
    ],
)
def test_from_state_rejects_bad_checkpoints(state: dict[str, Any], message: str) -> None:
    with pytest.raises(ConfigError, match="checkpoint: ge") as err:
        GrammaticalEvolution.from_state(SMALL, state)
    assert message in str(err.value)
