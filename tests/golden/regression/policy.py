"""toy-regression policy, compiled by dtcc 0.1.0.

Do not edit; recompile from the policy file.

Rules (dtcc policy DSL):

    if a - -b < 2.5 then
        value(1.5)
    else if min(a, b) >= 0.0 then
        value(-3.0)
    else
        value(0.30000000000000004)

Metrics: test MSE —; test rows —; training score (search objective) —; complexity M 46;
splits 2; depth 2; leaves 3.

NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch
of every test it reaches; '!=' is the IEEE exception and is true.
"""

import sys
from collections.abc import Sequence

ACTIONS: tuple[()] = ()
"""Empty: a regression policy returns a number, not an action."""

INPUTS: tuple[str, ...] = ('a', 'b')
"""The observation, in order:

    0  a: a
    1  b: b
"""


def _min(a: float, b: float) -> float:
    """Minimum as b if b < a else a, the same choice for NaN in every target."""
    return b if b < a else a


def predict(observation: Sequence[float]) -> float:
    """The model's answer for one row of 2 raw feature values (see INPUTS)."""
    if len(observation) != 2:
        raise ValueError(f"expected 2 inputs {INPUTS}, got {len(observation)}")
    a = float(observation[0])  # a
    b = float(observation[1])  # b
    if a - -b < 2.5:
        return 1.5
    elif _min(a, b) >= 0.0:
        return -3.0
    else:
        return 0.30000000000000004


act = predict
"""The same function under the name every dtcc policy module has."""


def main() -> None:
    """Command line: the inputs as numbers in INPUTS order; prints the answer."""
    args = sys.argv[1:]
    usage = "usage: python " + sys.argv[0] + " " + " ".join(INPUTS)
    if args in (["-h"], ["--help"]):
        print(usage)
        raise SystemExit(0)
    try:
        if len(args) != 2:
            raise ValueError(f"expected 2 numbers, got {len(args)}")
        observation = [float(arg) for arg in args]
    except ValueError as exc:
        print(usage, file=sys.stderr)
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    print(repr(act(observation)))


if __name__ == "__main__":
    main()
