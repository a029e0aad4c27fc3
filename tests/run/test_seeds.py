"""The table of named random streams: fixed numbers, unique within each kind."""

from __future__ import annotations

import numpy as np

from dtcc.kinds.registry import KINDS
from dtcc.run.seeds import PURPOSES, generator, key, sequence


def test_no_two_streams_of_one_kind_share_a_number() -> None:
    for kind in KINDS:
        numbers = [p.number for p in PURPOSES.values() if kind in p.kinds]
        assert numbers and len(numbers) == len(set(numbers)), kind


def test_every_stream_belongs_to_a_registered_kind() -> None:
    assert {k for p in PURPOSES.values() for k in p.kinds} <= set(KINDS)


def test_the_numbers_every_saved_run_depends_on() -> None:
    # Changing one changes every result of the kinds that draw from it.
    assert {name: p.number for name, p in PURPOSES.items()} == {
        "search": 0, "evaluation": 1, "test": 2, "umda": 3, "coevo_pairing": 4, "folds": 3,
        "adoption": 4, "cma": 0, "gp": 1, "vision_pairing": 2, "vision_episodes": 3,
        "behaviour_episode": 4, "behaviour_samples": 5, "vision_test": 6,
        "shared_evaluation": 5}


def test_a_stream_is_the_seed_sequence_of_its_key() -> None:
    assert key("evaluation", 3, 7) == (1, 3, 7)
    expected = np.random.SeedSequence(5, spawn_key=(1, 3, 7))
    assert sequence(5, "evaluation", 3, 7).generate_state(4).tolist() == \
        expected.generate_state(4).tolist()
    assert generator(5, "umda", 2).random() == \
        np.random.default_rng(np.random.SeedSequence(5, spawn_key=(3, 2))).random()
