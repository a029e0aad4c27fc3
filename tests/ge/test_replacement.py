"""The thesis' parent replacement, hand-checked case by case, and generational replacement.

Genotypes are one codon long and equal to an id, so each test reads which individual ended
up in which slot.
"""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.ge import replace_generation, replace_parents
from dtcc.ge.genotype import Population


def population(*ids: int) -> Population:
    return np.array([[i] for i in ids], dtype=np.int64)


def run(
    pop_fit: list[float],
    parents: list[int],
    kid_fit: list[float],
    protected: tuple[int, ...] = (),
) -> tuple[list[int], list[float]]:
    """Slots hold ids 0…n-1; offspring ids are 100, 101, … in offspring order."""
    n = len(pop_fit)
    mask = np.zeros(n, dtype=np.bool_)
    mask[list(protected)] = True
    pop, fit = replace_parents(
        population(*range(n)),
        np.array(pop_fit),
        np.array(parents, dtype=np.int64),
        population(*range(100, 100 + len(kid_fit))),
        np.array(kid_fit),
        mask,
    )
    return pop[:, 0].tolist(), fit.tolist()


def test_best_offspring_replaces_the_worst_parent_not_the_first() -> None:
    # Regression for the thesis code, which compared every offspring with its first parent
    # only (np.argmin over a map object is always 0): there, 3 < 5 and 0 < 5 would replace
    # nothing. The rule: best offspring (3) beats the worst parent (slot 1, fitness 1).
    assert run([5.0, 1.0], [0, 1], [3.0, 0.0]) == ([0, 100], [5.0, 3.0])


def test_best_offspring_found_wherever_it_is_in_the_pair() -> None:
    assert run([1.0, 5.0], [0, 1], [0.0, 3.0]) == ([101, 1], [3.0, 5.0])


def test_both_offspring_better_than_both_parents_replace_both() -> None:
    # best kid -> worst parent, other kid -> other parent
    assert run([2.0, 1.0], [0, 1], [7.0, 9.0]) == ([100, 101], [7.0, 9.0])


def test_two_offspring_beating_only_the_worse_parent_keep_the_better_parent() -> None:
    # kids 4 and 3 both beat parent 1 but not parent 5: only the best kid gets in.
    assert run([1.0, 5.0], [0, 1], [3.0, 4.0]) == ([101, 1], [4.0, 5.0])


def test_best_offspring_beats_both_other_beats_neither_new() -> None:
    # kid 9 beats both parents and takes the worst slot; kid 2 does not beat parent 5.
    assert run([5.0, 1.0], [0, 1], [2.0, 9.0]) == ([0, 101], [5.0, 9.0])


def test_no_offspring_better_changes_nothing_and_ties_never_replace() -> None:
    assert run([5.0, 1.0], [0, 1], [1.0, 0.5]) == ([0, 1], [5.0, 1.0])
    assert run([5.0, 1.0], [0, 1], [1.0, 1.0]) == ([0, 1], [5.0, 1.0])


def test_ties_among_parents_and_offspring_go_to_the_first() -> None:
    # Equal parents: the first is the "worst". Equal kids: the first is the "best".
    assert run([1.0, 1.0], [0, 1], [2.0, 2.0]) == ([100, 101], [2.0, 2.0])
    assert run([1.0, 1.0, 0.0], [0, 1, 2, 2], [2.0, 0.0, 3.0, 3.0]) == (
        [100, 1, 102],
        [2.0, 1.0, 3.0],
    )


def test_a_slot_overwritten_earlier_in_the_generation_is_compared_as_it_is_now() -> None:
    # Pair 0 puts kid 100 (5) into slot 0. Pair 1 also has slot 0 as a parent: its kid 102
    # (4) must face 5, the current occupant, not the stale 1 -- so it does not get in.
    got = run([1.0, 9.0, 9.0], [0, 1, 0, 2], [5.0, 0.0, 4.0, 0.0])
    assert got == ([100, 1, 2], [5.0, 9.0, 9.0])
    # ... but a later, better kid does replace the earlier one.
    got = run([1.0, 9.0, 9.0], [0, 1, 0, 2], [5.0, 0.0, 6.0, 0.0])
    assert got == ([102, 1, 2], [6.0, 9.0, 9.0])


def test_the_same_parent_twice_is_one_slot() -> None:
    # Slot 3 won both tournaments: only the best kid challenges it (kid 6 must not then
    # replace kid 7).
    got = run([0.0, 0.0, 0.0, 5.0], [3, 3], [7.0, 6.0])
    assert got == ([0, 1, 2, 100], [0.0, 0.0, 0.0, 7.0])


def test_protected_slot_is_never_replaced_and_the_kid_goes_for_the_other() -> None:
    got = run([1.0, 5.0], [0, 1], [9.0, 0.0], protected=(0,))
    assert got == ([0, 100], [1.0, 9.0])
    got = run([1.0, 5.0], [0, 1], [9.0, 8.0], protected=(0, 1))
    assert got == ([0, 1], [1.0, 5.0])


def test_odd_last_offspring_faces_its_single_parent() -> None:
    assert run([1.0, 1.0, 1.0], [0, 1, 2], [0.0, 0.0, 4.0]) == ([0, 1, 102], [1.0, 1.0, 4.0])


def test_replace_parents_does_not_modify_inputs() -> None:
    pop, fit = population(0, 1), np.array([1.0, 2.0])
    replace_parents(
        pop, fit, np.array([0, 1]), population(5, 6), np.array([9.0, 9.0]), np.zeros(2, bool)
    )
    assert pop.tolist() == [[0], [1]] and fit.tolist() == [1.0, 2.0]


def test_generational_replaces_all_but_protected() -> None:
    pop, fit = replace_generation(
        population(0, 1, 2),
        np.array([3.0, 9.0, 1.0]),
        np.array([1, 1, 1]),
        population(100, 101, 102),
        np.array([0.0, 0.0, 0.0]),
        np.array([False, True, False]),
    )
    assert pop[:, 0].tolist() == [100, 1, 102] and fit.tolist() == [0.0, 9.0, 0.0]


def test_generational_needs_one_offspring_per_slot() -> None:
    with pytest.raises(ValueError, match="needs 3 offspring, got 2"):
        replace_generation(
            population(0, 1, 2),
            np.zeros(3),
            np.array([0, 1]),
            population(5, 6),
            np.zeros(2),
            np.zeros(3, bool),
        )
