"""The best individual of each agent seat, with the leaves it learned: the run's answer."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from dtcc.errors import DtccError
from dtcc.kinds.team.evaluate import LeafData

__all__ = ["AgentBest", "read_bests"]


@dataclass(frozen=True)
class AgentBest:
    """One seat's best so far: its fitness, genotype, phenotype, generation and leaves."""

    fitness: float
    genotype: list[int]
    phenotype: str
    generation: int
    leaves: LeafData

    def to_json(self) -> dict[str, Any]:
        """Plain JSON for the checkpoint (floats round-trip exactly)."""
        return {"fitness": self.fitness, "genotype": self.genotype, "phenotype": self.phenotype,
                "generation": self.generation, "q": self.leaves.q,
                "visits": self.leaves.visits, "eps": self.leaves.eps}

    @staticmethod
    def from_json(data: Any, where: str) -> AgentBest:
        """Read :meth:`to_json` back, or one clear error."""
        try:
            return AgentBest(float(data["fitness"]), [int(c) for c in data["genotype"]],
                             str(data["phenotype"]), int(data["generation"]),
                             LeafData([[float(v) for v in row] for row in data["q"]],
                                      [[int(v) for v in row] for row in data["visits"]],
                                      [float(v) for v in data["eps"]]))
        except (KeyError, TypeError, ValueError) as exc:
            raise DtccError(where, f"corrupted checkpoint (best: {exc})") from None


def read_bests(state: dict[str, Any], seats: int, where: str) -> list[AgentBest | None]:
    """The checkpoint's best per seat (None where no valid individual was seen yet)."""
    raw = state.get("best")
    if not isinstance(raw, list) or len(raw) != seats:
        raise DtccError(where, f"corrupted checkpoint (best is not a list of {seats})")
    return [None if item is None else AgentBest.from_json(item, where) for item in raw]
