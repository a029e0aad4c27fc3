"""evil */ \"\"\" \\ task policy, compiled by dtcc 0.1.0.

Do not edit; recompile from the policy file.

Rules (dtcc policy DSL):

    if speed > load then
        action(0)
    else
        action(1)

Metrics: test mean ± std —; test episodes —; solved share —; solved —; train mean —;
complexity M 17.8; splits 1; depth 1; leaves 2.

NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch
of every test it reaches; '!=' is the IEEE exception and is true.
"""

import sys
from collections.abc import Sequence

ACTIONS: tuple[str, ...] = ('say "hi"\\ */', 'θ <b>&amp; | x')
"""Action names; ``act`` returns an index into this tuple."""

INPUTS: tuple[str, ...] = ('speed', 'load')
"""The observation, in order:

    0  speed: speed \"\"\" */ \\ |*_<b> [m/s */ ??=]
    1  load: load # `x` [kg]
"""


def act(observation: Sequence[float]) -> int:
    """The policy's answer for one raw observation of 2 numbers (see INPUTS)."""
    if len(observation) != 2:
        raise ValueError(f"expected 2 inputs {INPUTS}, got {len(observation)}")
    speed = float(observation[0])  # speed """ */ \ |*_<b> [m/s */ ??=]
    load = float(observation[1])  # load # `x` [kg]
    if speed > load:
        return 0  # say "hi"\ */
    else:
        return 1  # θ <b>&amp; | x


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
