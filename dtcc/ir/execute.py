"""Reference semantics of a whole program: feature stage, tree, output decoding.

``interpret`` says which leaf of a tree fires for the tree's inputs; a deployed policy also
scales raw observations and turns the leaf into what the environment receives. These two
functions are the ground truth every emitted artefact (Python, C) is compared with, bit for
bit, so they use the same IEEE helpers as the interpreter and the same operation order the
emitters print: min-max is ``(x - low) / (high - low)``.
"""

from __future__ import annotations

from collections.abc import Sequence

from dtcc.errors import DtccError
from dtcc.ir.features import stage_for
from dtcc.ir.interpret import interpret
from dtcc.ir.nodes import Action, Learned, Slot, Value
from dtcc.ir.program import Program

__all__ = ["act", "features"]


def features(program: Program, observation: Sequence[float]) -> tuple[float, ...]:
    """The tree's inputs for one raw observation.

    Raises:
        DtccError: the observation has the wrong length, or the feature stage is unknown or
            cannot run on the program's inputs (min-max scaling without a finite range).
    """
    if len(observation) != len(program.inputs):
        raise DtccError("execute", f"expected {len(program.inputs)} inputs, "
                                   f"got {len(observation)}")
    raw = tuple(float(x) for x in observation)
    return stage_for(program.features.kind, program.inputs).scalar(program.inputs)(raw)


def act(program: Program, observation: Sequence[float]) -> int | tuple[float, ...] | float:
    """What the program answers for one raw observation.

    Discrete actions and class labels give the action index, continuous policies the
    action-table row of the slot, regression trees the leaf's value (always a float).

    Raises:
        DtccError: as ``features``, or the firing leaf is still ``Learned()`` or does not
            fit the program's outputs.
    """
    leaf = interpret(program.tree, features(program, observation))
    kind = program.outputs.kind
    match leaf.output:
        case Action(k=k) if kind in ("discrete", "classes"):
            return k
        case Slot(k=k) if kind == "continuous" and k < len(program.outputs.table):
            return tuple(float(v) for v in program.outputs.table[k])
        case Value(v=v) if kind == "regression":
            return float(v)
        case Learned():
            raise DtccError("execute", f"leaf {leaf.id} is unresolved (Learned)")
        case Action() | Slot() | Value():
            raise DtccError("execute", f"leaf {leaf.id}: {leaf.output!r} does not fit a "
                                       f"{kind} program")
        case _:
            raise TypeError(f"not a leaf output: {type(leaf.output).__name__}")
