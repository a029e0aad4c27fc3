"""Replacement operators, hand-checked case by case: the thesis' own-parent rule
(``parents``), dtcc's pairwise variant (``pairs``) and generational replacement.

Genotypes are one codon long and equal to an id, so each test reads which individual ended
up in which slot.
"""

from __future__ import annotations

import numpy as np
import pytest

from dtcc.ge import ReplacementOp, replace_generation, replace_pairs, replace_parents
from dtcc.ge.genotype import Population


def population(*ids: int) -> Population:
    return np.array([[i] for i in ids], dtype=np.int64)


def run(
    pop_fit: list[float],
    parents: list[int],
    kid_fit: list[float],
    protected: tuple[int, ...] = (),
    op: ReplacementOp = replace_pairs,
) -> tuple[list[int], list[float]]:
    """Slots hold ids 0…n-1; offspring ids are 100, 101, … in offspring order."""
    n = len(pop_fit)
    mask = np.zeros(n, dtype=np.bool_)
    mask[list(protected)] = True
    pop, fit = op(
        population(*range(n)),
        np.array(pop_fit),
        np.array(parents, dtype=np.int64),
        population(*range(100, 100 + len(kid_fit))),
        np.array(kid_fit),
        mask,
    )
    return pop[:, 0].tolist(), fit.tolist()


def own(pop_fit: list[float], parents: list[int], kid_fit: list[float],
        protected: tuple[int, ...] = ()) -> tuple[list[int], list[float]]:
    """``run`` with the thesis' rule, ``replace_parents``."""
    return run(pop_fit, parents, kid_fit, protected, op=replace_parents)


def test_thesis_offspring_challenges_only_its_own_parent() -> None:
    # p_x = 0: kid 100 is slot 0's mutated copy, kid 101 slot 1's. Kid 100 (3) is worse than
    # its parent (5) and must not take slot 1 (fitness 1) although it beats it; kid 101 (0)
    # beats nobody. The pairwise variant would put kid 100 into slot 1.
    assert own([5.0, 1.0], [0, 1], [3.0, 0.0]) == ([0, 1], [5.0, 1.0])
    assert run([5.0, 1.0], [0, 1], [3.0, 0.0]) == ([0, 100], [5.0, 3.0])
    assert own([5.0, 1.0], [0, 1], [6.0, 2.0]) == ([100, 101], [6.0, 2.0])


def test_thesis_parent_selected_twice_keeps_its_best_better_offspring() -> None:
    # Slot 1 won three tournaments; its kids 4, 7, 6 are settled in order against the
    # current occupant: 4 > 1 gets in, 7 > 4 replaces it, 6 < 7 does not.
    got = own([0.0, 1.0, 0.0], [1, 1, 1], [4.0, 7.0, 6.0])
    assert got == ([0, 101, 2], [0.0, 7.0, 0.0])


def test_thesis_rule_ties_and_protected_slots_never_replace() -> None:
    assert own([5.0, 1.0], [0, 1], [5.0, 1.0]) == ([0, 1], [5.0, 1.0])
    assert own([1.0, 5.0], [0, 1], [9.0, 9.0], protected=(0,)) == ([0, 101], [1.0, 9.0])


def test_thesis_rule_does_not_modify_inputs() -> None:
    pop, fit = population(0, 1), np.array([1.0, 2.0])
    replace_parents(
        pop, fit, np.array([0, 1]), population(5, 6), np.array([9.0, 9.0]), np.zeros(2, bool)
    )
    assert pop.tolist() == [[0], [1]] and fit.tolist() == [1.0, 2.0]


def test_best_offspring_replaces_the_worst_parent_not_the_first() -> None:
    # Pairwise variant: best offspring (3) beats the worst parent (slot 1, fitness 1).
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


def test_replace_pairs_does_not_modify_inputs() -> None:
    pop, fit = population(0, 1), np.array([1.0, 2.0])
    replace_pairs(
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
