"""MountainCar-v0 policy, compiled by dtcc 0.1.0.

Do not edit; recompile from the policy file.

Rules (dtcc policy DSL):

    if velocity < 1e-05 then
        if position / velocity <= -0.5 then
            action(2)
        else
            action(0)
    else if max(position, -0.0) != abs(velocity) then
        action(2)
    else
        action(1)

Metrics: test mean ± std -110.3 ± 8.25; test episodes 1000; solved share —; solved —;
train mean —; complexity M 71.7; splits 3; depth 2; leaves 4.

NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch
of every test it reaches; '!=' is the IEEE exception and is true.
"""

import math
import sys
from collections.abc import Sequence

ACTIONS: tuple[str, ...] = ('push left', 'no push', 'push right')
"""Action names; ``act`` returns an index into this tuple."""

INPUTS: tuple[str, ...] = ('position', 'velocity')
"""The observation, in order:

    0  position: car position p [m]
    1  velocity: car velocity v [m/s]
"""


def _div(a: float, b: float) -> float:
    """IEEE division: x / +-0 is +-inf, 0 / 0 and NaN give NaN (Python's / would raise)."""
    try:
        return a / b
    except ZeroDivisionError:
        if a != a or a == 0.0:
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)


def _max(a: float, b: float) -> float:
    """Maximum as b if b > a else a, the same choice for NaN in every target."""
    return b if b > a else a


def act(observation: Sequence[float]) -> int:
    """The policy's answer for one raw observation of 2 numbers (see INPUTS)."""
    if len(observation) != 2:
        raise ValueError(f"expected 2 inputs {INPUTS}, got {len(observation)}")
    position = float(observation[0])  # car position p [m]
    velocity = float(observation[1])  # car velocity v [m/s]
    if velocity < 1e-05:
        if _div(position, velocity) <= -0.5:
            return 2  # push right
        else:
            return 0  # push left
    elif _max(position, -0.0) != abs(velocity):
        return 2  # push right
    else:
        return 1  # no push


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
    print(ACTIONS[act(observation)])


if __name__ == "__main__":
    main()
