"""CartPole-v1 policy, compiled by dtcc 0.1.0.

Do not edit; recompile from the policy file.

Rules (dtcc policy DSL):

    if pole_angle < 0.022 then
        if pole_velocity >= -0.3 then
            action(1)
        else
            action(0)
    else
        action(1)

Metrics: test mean ± std 500 ± 0; test episodes 100; solved share 100 %; solved yes;
train mean 498.2; complexity M 35.6; splits 2; depth 2; leaves 3.

NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch
of every test it reaches; '!=' is the IEEE exception and is true.
"""

import sys
from collections.abc import Sequence

ACTIONS: tuple[str, ...] = ('push left', 'push right')
"""Action names; ``act`` returns an index into this tuple."""

INPUTS: tuple[str, ...] = ('cart_position', 'cart_velocity', 'pole_angle', 'pole_velocity')
"""The observation, in order:

    0  cart_position: cart position x [m]
    1  cart_velocity: cart velocity v [m/s]
    2  pole_angle: pole angle θ [rad]
    3  pole_velocity: pole angular velocity ω [rad/s]
"""


def act(observation: Sequence[float]) -> int:
    """The policy's answer for one raw observation of 4 numbers (see INPUTS)."""
    if len(observation) != 4:
        raise ValueError(f"expected 4 inputs {INPUTS}, got {len(observation)}")
    pole_angle = float(observation[2])  # pole angle θ [rad]
    pole_velocity = float(observation[3])  # pole angular velocity ω [rad/s]
    if pole_angle < 0.022:
        if pole_velocity >= -0.3:
            return 1  # push right
        else:
            return 0  # push left
    else:
        return 1  # push right


def main() -> None:
    """Command line: the inputs as numbers in INPUTS order; prints the answer."""
    args = sys.argv[1:]
    usage = "usage: python " + sys.argv[0] + " " + " ".join(INPUTS)
    if args in (["-h"], ["--help"]):
        print(usage)
        raise SystemExit(0)
    try:
        if len(args) != 4:
            raise ValueError(f"expected 4 numbers, got {len(args)}")
        observation = [float(arg) for arg in args]
    except ValueError as exc:
        print(usage, file=sys.stderr)
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    print(ACTIONS[act(observation)])


if __name__ == "__main__":
    main()
