"""The Search seam: what every optimiser of a run kind offers the loop.

The shape is evosax's and Nevergrad's: the optimiser holds no random generator (the run
passes generation ``g``'s, drawn from the run's ``SeedSequence``), evaluation happens
outside it (wherever the executor puts it), and its whole state is plain JSON, so a
checkpoint is that state and a resume is ``from_state(settings, state)`` of it, where
``settings`` is what the search is built from. GE (``dtcc.ge.GrammaticalEvolution``),
UMDA_c (``dtcc.kinds.continuous.umda.UMDA``), the table search
(``dtcc.kinds.tabular.search.TableSearch``, best-wise GE or NSGA-II), CMA-ES
(``dtcc.kinds.vision.cmaes.KernelCMA``) and tree GP (``dtcc.kinds.vision.gp.TreeGP``) all
have this shape; ``tests/run/test_search_seam.py`` holds each of them to it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol, TypeVar, runtime_checkable

import numpy as np

__all__ = ["Search"]

S = TypeVar("S", contravariant=True)


@runtime_checkable
class Search(Protocol[S]):
    """Ask candidates with the generation's generator, tell their scores, save the state."""

    def ask(self, rng: np.random.Generator) -> Any:
        """The candidates of the next generation (the first ask: the initial population)."""

    def tell(self, scores: Any) -> None:
        """The scores of the last ask's candidates, in order (higher is better)."""

    def state(self) -> dict[str, Any]:
        """Everything needed to continue exactly, as plain JSON."""

    @classmethod
    def from_state(cls, settings: S, state: Mapping[str, Any]) -> Any:
        """The search ``state`` describes, built from ``settings`` (its constructor's)."""
