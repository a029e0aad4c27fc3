"""breast_cancer:target policy, compiled by dtcc 0.1.0.

Do not edit; recompile from the policy file.

Rules (dtcc policy DSL; each name is its scaled input (x - low) / (high - low)):

    if worst_radius < 0.32 then
        if worst_concave_points > mean_texture then
            action(1)
        else
            action(0)
    else
        action(1)

Metrics: test accuracy 0.9211; test rows 114; training score (search objective) 0.9035;
complexity M 35.6; splits 2; depth 2; leaves 3.

NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch
of every test it reaches; '!=' is the IEEE exception and is true.
"""

import sys
from collections.abc import Sequence

ACTIONS: tuple[str, ...] = ('benign', 'malignant')
"""Class labels; ``predict`` returns an index into this tuple."""

INPUTS: tuple[str, ...] = ('worst_radius', 'mean_texture', 'worst_concave_points')
"""The observation, in order:

    0  worst_radius: worst radius
    1  mean_texture: mean texture
    2  worst_concave_points: worst concave points
"""


def predict(observation: Sequence[float]) -> int:
    """The model's answer for one row of 3 raw feature values (see INPUTS)."""
    if len(observation) != 3:
        raise ValueError(f"expected 3 inputs {INPUTS}, got {len(observation)}")
    worst_radius = float(observation[0])  # worst radius
    worst_radius_scaled = (worst_radius - 7.93) / 28.11  # in [0, 1]
    mean_texture = float(observation[1])  # mean texture
    mean_texture_scaled = (mean_texture - 9.71) / 29.57  # in [0, 1]
    worst_concave_points = float(observation[2])  # worst concave points
    worst_concave_points_scaled = (worst_concave_points - 0.0) / 0.291  # in [0, 1]
    if worst_radius_scaled < 0.32:
        if worst_concave_points_scaled > mean_texture_scaled:
            return 1  # malignant
        else:
            return 0  # benign
    else:
        return 1  # malignant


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
