"""MountainCarContinuous-v0 policy, compiled by dtcc 0.1.0.

Do not edit; recompile from the policy file.

Rules (dtcc policy DSL):

    if velocity > 0.0 then
        slot(1)
    else if position < -0.85 then
        slot(2)
    else
        slot(0)

Metrics: test mean ± std 93.7 ± —; test episodes —; solved share —; solved —; train mean
—; complexity M 35.6; splits 2; depth 2; leaves 3.

NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch
of every test it reaches; '!=' is the IEEE exception and is true.
"""

import sys
from collections.abc import Sequence

ACTIONS: tuple[tuple[float, ...], ...] = ((-1.0, 0.0), (1.0, 0.5), (0.25, -0.0))
"""The evolved continuous action table: ``act`` returns one of these rows."""

INPUTS: tuple[str, ...] = ('position', 'velocity')
"""The observation, in order:

    0  position: car position p [m]
    1  velocity: car velocity v [m/s]
"""


def act(observation: Sequence[float]) -> tuple[float, ...]:
    """The policy's answer for one raw observation of 2 numbers (see INPUTS)."""
    if len(observation) != 2:
        raise ValueError(f"expected 2 inputs {INPUTS}, got {len(observation)}")
    position = float(observation[0])  # car position p [m]
    velocity = float(observation[1])  # car velocity v [m/s]
    if velocity > 0.0:
        return (1.0, 0.5)  # slot 1
    elif position < -0.85:
        return (0.25, -0.0)  # slot 2
    else:
        return (-1.0, 0.0)  # slot 0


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
    print(" ".join(repr(v) for v in act(observation)))


if __name__ == "__main__":
    main()
