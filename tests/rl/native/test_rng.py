"""The kernels' seeding and PCG64 stream are numpy's, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from dtcc.rl.episodes import BRANCHES, Seed, SeedKey, SplitSeed, episode_seeds, generator
from dtcc.rl.native.rng import (
    branch_entropies,
    branch_entropy,
    episode_stream,
    next_double,
    pcg64_words,
    seed_pcg64,
    seeded_pcg64,
)

SEEDS = [0, 1, 5, 2**32 - 1, 2**32, 12345678901234, 2**63 + 7, 2**64 - 1]


@pytest.mark.parametrize("seed", SEEDS)
def test_reset_seeding_and_doubles_match_numpy(seed: int) -> None:
    state = seeded_pcg64(np.uint64(seed))
    reference = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
    assert pcg64_words(state) == reference.bit_generator.state["state"]
    assert [next_double(state) for _ in range(2000)] == reference.random(2000).tolist()


def test_many_random_reset_seeds_match_numpy() -> None:
    rng = np.random.default_rng(3)
    for seed in rng.integers(0, 2**63, 300).tolist() + [s | 1 << 63 for s in range(50)]:
        state = seeded_pcg64(np.uint64(seed))
        reference = np.random.PCG64(np.random.SeedSequence(seed))
        assert pcg64_words(state) == reference.state["state"], seed


@njit(cache=True)
def _q_state(entropy: np.ndarray) -> np.ndarray:  # type: ignore[type-arg]
    rng = np.zeros(4, dtype=np.uint64)
    seed_pcg64(entropy, entropy.size, np.zeros(12, dtype=np.uint64), rng)
    return rng


ROOTS = [3, 2**40 + 9, np.random.SeedSequence(5).spawn(4)[3],
         np.random.SeedSequence([1, 2, 3, 2**33]).spawn(2)[1].spawn(3)[2],
         np.random.SeedSequence(2**130 + 17, spawn_key=(7, 2**35)),
         SeedKey(2**130 + 17, (7, 2**35)), SeedKey(0, (1, 4, 9)),
         SplitSeed(SeedKey(3, (5,)), SeedKey(3, (1, 2, 8))),
         SplitSeed(SeedKey(3, (1, 2, 8)), SeedKey(2**40, (5,)))]


@pytest.mark.parametrize("root", ROOTS, ids=range(len(ROOTS)))
def test_branch_streams_match_dtcc_episodes(root: Seed) -> None:
    for stream, top in (("train", 0), ("test", 1 << 63)):
        entropy = branch_entropy(root, BRANCHES[stream])
        got = episode_stream(entropy, 40, np.uint64(top)).tolist()
        assert got == episode_seeds(root, 40, stream)  # type: ignore[arg-type]
    q = _q_state(branch_entropy(root, BRANCHES["q"]))
    assert pcg64_words(q) == generator(root, "q").bit_generator.state["state"]
    together = branch_entropies(root, (BRANCHES["train"], BRANCHES["q"]))
    assert [a.tolist() for a in together] == [branch_entropy(root, BRANCHES["train"]).tolist(),
                                              branch_entropy(root, BRANCHES["q"]).tolist()]


@pytest.mark.parametrize("key", [SeedKey(0, (1, 4, 9)), SeedKey(2**70 + 3, (0, 2**40))])
def test_a_seed_key_gives_the_streams_of_the_sequence_it_names(key: SeedKey) -> None:
    """The gymnasium path's streams from a key are those of its built ``SeedSequence``."""
    built = np.random.SeedSequence(key.entropy, spawn_key=key.spawn_key)
    for stream in ("train", "test"):
        assert episode_seeds(key, 30, stream) == episode_seeds(built, 30, stream)  # type: ignore[arg-type]
    for name in ("q", "noise"):
        assert (generator(key, name).random(20).tolist()  # type: ignore[arg-type]
                == generator(built, name).random(20).tolist())  # type: ignore[arg-type]
