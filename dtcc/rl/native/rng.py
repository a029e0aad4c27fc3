"""numpy's seeding and PCG64 stream, re-implemented for numba, bit for bit.

The gymnasium path seeds every episode with ``env.reset(seed=s)``: a ``SeedSequence(s)``
hashed into a PCG64 state, whose first doubles draw the initial state. In Python that costs
about 60 µs an episode, longer than a short episode itself, so the native kernels do the
same hashing and the same 128-bit LCG here. Every function mirrors numpy's definition
(``numpy/random/bit_generator.pyx``: ``hashmix``, ``mix``, ``mix_entropy``,
``generate_state``; ``pcg64.h``: ``pcg64_set_seed``, XSL-RR output; ``next_double``) and
the tests compare them with numpy itself on many seeds, so a numpy change fails a test
rather than a run.

Integers are carried as ``uint64`` throughout (numba turns mixed signed/unsigned arithmetic
into floats); 32-bit words are masked explicitly. A PCG64 state is a ``uint64[4]`` array:
state high, state low, increment high, increment low.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dtcc.jit import njit
from dtcc.rl.episodes import Seed, SplitSeed, branch_root, root_fields

__all__ = ["branch_entropies", "branch_entropy", "entropy_words", "episode_stream",
           "next_double", "pcg64_words", "seed_integer", "seed_pcg64", "seed_state",
           "seeded_pcg64", "stream_seeds"]

_M32 = np.uint64(0xFFFFFFFF)
_INIT_A = np.uint64(0x43B0D7E5)
_MULT_A = np.uint64(0x931E8875)
_INIT_B = np.uint64(0x8B51F9DD)
_MULT_B = np.uint64(0x58F38DED)
_MIX_L = np.uint64(0xCA01F9DD)
_MIX_R = np.uint64(0x4973F715)
_XSHIFT = np.uint64(16)
_POOL = 4
_S32 = np.uint64(32)
_S11 = np.uint64(11)
_S58 = np.uint64(58)
_S63 = np.uint64(63)
_S64 = np.uint64(64)
_ONE = np.uint64(1)
_ZERO = np.uint64(0)
_MUL_HI = np.uint64(0x2360ED051FC65DA4)  # PCG's default 128-bit multiplier, high word
_MUL_LO = np.uint64(0x4385DF649FCCF645)
_DOUBLE = 1.0 / 9007199254740992.0  # 2**-53


@njit(cache=True, inline="always")
def _hashmix(value: Any, const: Any) -> tuple[Any, Any]:
    """One ``hashmix`` step; returns (mixed value, advanced hash constant)."""
    value = (value ^ const) & _M32
    const = (const * _MULT_A) & _M32
    value = (value * const) & _M32
    return value ^ (value >> _XSHIFT), const


@njit(cache=True, inline="always")
def _mix(x: Any, y: Any) -> Any:
    result = ((_MIX_L * x) - (_MIX_R * y)) & _M32
    return result ^ (result >> _XSHIFT)


@njit(cache=True, inline="always")
def _pool(entropy: Any, n_entropy: int, pool: Any) -> None:
    """``mix_entropy``: the 4-word pool of an assembled entropy (32-bit words)."""
    const = _INIT_A
    for i in range(_POOL):
        word = entropy[i] if i < n_entropy else _ZERO
        pool[i], const = _hashmix(word, const)
    for src in range(_POOL):
        for dst in range(_POOL):
            if src != dst:
                hashed, const = _hashmix(pool[src], const)
                pool[dst] = _mix(pool[dst], hashed)
    for src in range(_POOL, n_entropy):
        for dst in range(_POOL):
            hashed, const = _hashmix(entropy[src], const)
            pool[dst] = _mix(pool[dst], hashed)


@njit(cache=True, inline="always")
def _generate(pool: Any, out: Any, n_words: int) -> None:
    """``generate_state(n_words, uint32)`` of a pool into ``out`` (uint64-held words)."""
    const = _INIT_B
    for i in range(n_words):
        value = (pool[i % _POOL] ^ const) & _M32
        const = (const * _MULT_B) & _M32
        value = (value * const) & _M32
        out[i] = value ^ (value >> _XSHIFT)


@njit(cache=True, inline="always")
def _mulhi(a: Any, b: Any) -> Any:
    """High 64 bits of the 128-bit product of two uint64 values."""
    a_lo, a_hi = a & _M32, a >> _S32
    b_lo, b_hi = b & _M32, b >> _S32
    p0, p1, p2 = a_lo * b_lo, a_lo * b_hi, a_hi * b_lo
    carry = ((p0 >> _S32) + (p1 & _M32) + (p2 & _M32)) >> _S32
    return a_hi * b_hi + (p1 >> _S32) + (p2 >> _S32) + carry


@njit(cache=True, inline="always")
def _step(rng: Any) -> None:
    """State = state * multiplier + increment (mod 2**128)."""
    hi, lo = rng[0], rng[1]
    new_lo = lo * _MUL_LO
    new_hi = _mulhi(lo, _MUL_LO) + hi * _MUL_LO + lo * _MUL_HI
    summed = new_lo + rng[3]
    rng[0] = new_hi + rng[2] + (_ONE if summed < new_lo else _ZERO)
    rng[1] = summed


@njit(cache=True, inline="always")
def _next64(rng: Any) -> Any:
    _step(rng)
    hi, lo = rng[0], rng[1]
    value, rot = hi ^ lo, hi >> _S58
    return (value >> rot) | (value << ((_S64 - rot) & _S63))


@njit(cache=True, inline="always")
def next_double(rng: Any) -> float:
    """``Generator.random()``: the next uniform double in [0, 1) of a PCG64 state."""
    return float(_next64(rng) >> _S11) * _DOUBLE


@njit(cache=True, inline="always")
def _seed_from_words(words: Any, rng: Any) -> None:
    """``PCG64(seed_sequence)`` from its ``generate_state(4, uint64)`` as 8 32-bit words."""
    s_hi = words[0] | (words[1] << _S32)
    s_lo = words[2] | (words[3] << _S32)
    i_hi = words[4] | (words[5] << _S32)
    i_lo = words[6] | (words[7] << _S32)
    rng[0], rng[1] = _ZERO, _ZERO
    rng[2] = (i_hi << _ONE) | (i_lo >> _S63)  # inc = (initseq << 1) | 1
    rng[3] = (i_lo << _ONE) | _ONE
    _step(rng)
    low = rng[1] + s_lo
    rng[0] = rng[0] + s_hi + (_ONE if low < rng[1] else _ZERO)
    rng[1] = low
    _step(rng)


@njit(cache=True, inline="always")
def seed_pcg64(entropy: Any, n_entropy: int, work: Any, rng: Any) -> None:
    """``PCG64(SeedSequence)`` of an assembled entropy into ``rng``; ``work`` is uint64[12]."""
    _pool(entropy, n_entropy, work[:4])
    _generate(work[:4], work[4:], 8)
    _seed_from_words(work[4:], rng)


@njit(cache=True, inline="always")
def seed_integer(seed: Any, work: Any, rng: Any) -> None:
    """The PCG64 state ``env.reset(seed=seed)`` gives an environment (seed < 2**64).

    ``np.random.SeedSequence(seed)``: the seed's 32-bit words (one if it fits), no spawn
    key. ``work`` is a uint64[14] scratch array, so no episode allocates.
    """
    work[12], work[13] = seed & _M32, seed >> _S32
    seed_pcg64(work[12:], 2 if seed >> _S32 else 1, work[:12], rng)


@njit(cache=True)
def seeded_pcg64(seed: Any) -> Any:
    """A new PCG64 state for ``seed``, as ``seed_integer`` (tests and one-off draws)."""
    rng = np.zeros(4, dtype=np.uint64)
    seed_integer(seed, np.zeros(14, dtype=np.uint64), rng)
    return rng


@njit(cache=True, inline="always")
def stream_seeds(entropy: Any, n_entropy: int, top: Any, work: Any, out: Any) -> None:
    """``dtcc.rl.episodes.episode_seeds`` of an assembled entropy, into ``out``.

    ``generate_state(n, uint64)``, each word halved, with the stream's top bit (test seeds)
    set.
    """
    _pool(entropy, n_entropy, work[:4])
    pool = work[:4]
    const = _INIT_B
    halves = work[4:6]
    for i in range(out.size):
        for h in range(2):
            value = (pool[(2 * i + h) % _POOL] ^ const) & _M32
            const = (const * _MULT_B) & _M32
            value = (value * const) & _M32
            halves[h] = value ^ (value >> _XSHIFT)
        out[i] = ((halves[0] | (halves[1] << _S32)) >> _ONE) | top


@njit(cache=True)
def episode_stream(entropy: Any, n: int, top: Any) -> Any:
    """A stream's ``n`` episode seeds, as ``stream_seeds`` (for callers outside a kernel)."""
    out = np.empty(n, dtype=np.uint64)
    stream_seeds(entropy, entropy.size, top, np.zeros(6, dtype=np.uint64), out)
    return out


def branch_entropy(seed: Seed, branch: int) -> np.ndarray[Any, Any]:
    """The assembled entropy words of ``dtcc.rl.episodes``' branch ``branch`` of a seed.

    numpy pads the run entropy to the pool size when a spawn key follows, then appends the
    spawn key's words; a branch is the root's spawn key plus one element.
    """
    return branch_entropies(seed, (branch,))[0]


def branch_entropies(seed: Seed, branches: tuple[int, ...]) -> list[np.ndarray[Any, Any]]:
    """``branch_entropy`` of several branches of one seed, its own words read once."""
    if isinstance(seed, SplitSeed):  # each branch from its own root
        return [branch_entropies(branch_root(seed, b), (b,))[0] for b in branches]
    entropy, spawn_key = root_fields(seed)
    values = [entropy] if isinstance(entropy, int) else list(entropy or ())
    words = [w for v in values for w in entropy_words(int(v))]
    words += [0] * (_POOL - len(words))
    words += [w for v in spawn_key for w in entropy_words(int(v))]
    if all(b < 1 << 32 for b in branches):  # one word each: one array, a row per branch
        return list(np.array([[*words, b] for b in branches], dtype=np.uint64))
    return [np.array(words + entropy_words(b), dtype=np.uint64) for b in branches]


def entropy_words(value: int) -> list[int]:
    """A non-negative integer as numpy's little-endian 32-bit words (0 is one word)."""
    words = [value & 0xFFFFFFFF]
    value >>= 32
    while value:
        words.append(value & 0xFFFFFFFF)
        value >>= 32
    return words


def seed_state(state: dict[str, Any]) -> np.ndarray[Any, Any]:
    """A PCG64 ``bit_generator.state`` dict as the kernels' ``uint64[4]`` state.

    Raises:
        ValueError: The generator holds a buffered 32-bit half, which no double draw reads
            (the kernels only ever draw doubles).
    """
    if state.get("has_uint32"):
        raise ValueError("a PCG64 state with a buffered uint32 cannot be continued natively")
    inner, mask = state["state"], (1 << 64) - 1
    words = (inner["state"] >> 64, inner["state"] & mask, inner["inc"] >> 64, inner["inc"] & mask)
    return np.array(words, dtype=np.uint64)


def pcg64_words(state: np.ndarray[Any, Any]) -> dict[str, int]:
    """The kernels' ``uint64[4]`` state back as numpy's ``{"state", "inc"}`` integers."""
    hi, lo, inc_hi, inc_lo = (int(v) for v in state)
    return {"state": (hi << 64) | lo, "inc": (inc_hi << 64) | inc_lo}
