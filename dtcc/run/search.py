"""The Search seam: what every optimiser of a run kind offers the loop.

The shape is evosax's and Nevergrad's: the optimiser holds no random generator (the run
passes generation ``g``'s, drawn from the run's ``SeedSequence``), evaluation happens
outside it (wherever the executor puts it), and its whole state is plain JSON, so a
checkpoint is that state and a resume is ``from_state`` of it. GE
(``dtcc.ge.GrammaticalEvolution``), UMDA_c (``dtcc.coevo.UMDA``) and the table search
(``dtcc.tabular.search.TableSearch``, best-wise GE or NSGA-II) have this shape; CMA-ES and
tree GP plug in the same way.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

__all__ = ["Search"]


@runtime_checkable
class Search(Protocol):
    """Ask candidates with the generation's generator, tell their scores, save the state."""

    def ask(self, rng: np.random.Generator) -> Any:
        """The candidates of the next generation (the first ask: the initial population)."""

    def tell(self, scores: Any) -> None:
        """The scores of the last ask's candidates, in order (higher is better)."""

    def state(self) -> dict[str, Any]:
        """Everything needed to continue exactly, as plain JSON."""

