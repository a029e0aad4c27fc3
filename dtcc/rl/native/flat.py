"""A genotype mapped to the native kernels' arrays: what a mapper hands the native evaluator.

It lives in ``dtcc.rl`` (not beside the mapper in ``dtcc.ge``) so that the evaluator, which
scores trees and never sees a genotype, can name it without importing the GE layer.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from dtcc.ir.nodes import Leaf, Learned, Output
from dtcc.rl.fitness import fixed_actions

__all__ = ["FlatGenome"]

_Array = np.ndarray[Any, Any]


@dataclass(frozen=True, slots=True)
class FlatGenome:
    """A mapped genotype as the kernels take it, and what its leaves output.

    ``arrays`` are ``FlatTree``'s nodes, values, code and consts plus ``[root, stack]``;
    ``plans[i]`` indexes leaf ``i``'s output in ``outputs``.
    """

    arrays: tuple[_Array, _Array, _Array, _Array, _Array]
    plans: _Array
    outputs: tuple[Output, ...]

    def forced(self, n_actions: int, slots: bool) -> _Array:
        """``fixed_actions`` of the tree (``-1`` for learned leaves), with its errors.

        The kernels only read it, so trees of learned leaves share one array per size.
        """
        if all(isinstance(o, Learned) for o in self.outputs):
            return _all_learned(self.plans.size)
        found = [Leaf(i, self.outputs[p]) for i, p in enumerate(self.plans.tolist())]
        return np.array(fixed_actions(found[0], n_actions, -1, slots, found), dtype=np.int64)


@functools.lru_cache(maxsize=256)
def _all_learned(n_leaves: int) -> _Array:
    """``n_leaves`` times ``-1``, one shared copy per size.

    Writable, though never written: a read-only array is another numba type, so another
    compilation of the kernels.
    """
    return np.full(n_leaves, -1, dtype=np.int64)
