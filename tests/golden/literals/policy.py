"""literals policy, compiled by dtcc 0.1.0.

Do not edit; recompile from the policy file.

Rules (dtcc policy DSL):

    if u0 < 0.30000000000000004 then
        action(1)
    else if u1 >= -0.0 then
        action(0)
    else if u2 * 1.7976931348623157e+308 < 5e-324 then
        action(2)
    else if u0 - u1 <= 2.2250738585072014e-308 then
        action(1)
    else if u2 / 3.0 == 1e-05 then
        action(0)
    else
        action(1)

Metrics: test mean ± std —; test episodes —; solved share —; solved —; train mean —;
complexity M 91.7; splits 5; depth 5; leaves 6.

NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch
of every test it reaches; '!=' is the IEEE exception and is true.
"""

import math
import sys
from collections.abc import Sequence

ACTIONS: tuple[str, ...] = ('low', 'mid', 'high')
"""Action names; ``act`` returns an index into this tuple."""

INPUTS: tuple[str, ...] = ('u0', 'u1', 'u2')
"""The observation, in order:

    0  u0: signal 0 s0 [V]
    1  u1: signal 1 s1 [V]
    2  u2: signal 2 s2 [V]
"""


def _div(a: float, b: float) -> float:
    """IEEE division: x / +-0 is +-inf, 0 / 0 and NaN give NaN (Python's / would raise)."""
    try:
        return a / b
    except ZeroDivisionError:
        if a != a or a == 0.0:
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)


def act(observation: Sequence[float]) -> int:
    """The policy's answer for one raw observation of 3 numbers (see INPUTS)."""
    if len(observation) != 3:
        raise ValueError(f"expected 3 inputs {INPUTS}, got {len(observation)}")
    u0 = float(observation[0])  # signal 0 s0 [V]
    u1 = float(observation[1])  # signal 1 s1 [V]
    u2 = float(observation[2])  # signal 2 s2 [V]
    if u0 < 0.30000000000000004:
        return 1  # mid
    elif u1 >= -0.0:
        return 0  # low
    elif u2 * 1.7976931348623157e+308 < 5e-324:
        return 2  # high
    elif u0 - u1 <= 2.2250738585072014e-308:
        return 1  # mid
    elif _div(u2, 3.0) == 1e-05:
        return 0  # low
    else:
        return 1  # mid


def main() -> None:
    """Command line: the inputs as numbers in INPUTS order; prints the answer."""
    args = sys.argv[1:]
    usage = "usage: python " + sys.argv[0] + " " + " ".join(INPUTS)
    if args in (["-h"], ["--help"]):
        print(usage)
        raise SystemExit(0)
    try:
        if len(args) != 3:
            raise ValueError(f"expected 3 numbers, got {len(args)}")
        observation = [float(arg) for arg in args]
    except ValueError as exc:
        print(usage, file=sys.stderr)
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    print(ACTIONS[act(observation)])


if __name__ == "__main__":
    main()
