"""``dtcc.curves``: the run figures' ticks, and where the curves' pixels land."""

from __future__ import annotations

import io
import math
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

from dtcc.curves import BLUE, GREEN, RED, Curve, Frame, curves_png, nice_ticks, render


@pytest.mark.parametrize(("low", "high"), [(0.0, 475.0), (-3.34, 0.9), (5.0, 5.0), (0.0, 1e-9),
                                           (-2e9, 3e9), (0.0, 60.0), (-21.4, -20.3)])
def test_ticks_are_round_steps_inside_a_range_that_holds_the_data(low: float,
                                                                  high: float) -> None:
    lo, hi, ticks = nice_ticks(low, high)
    assert lo <= low and hi >= high and lo < hi
    assert 3 <= len(ticks) <= 12 and all(lo <= t <= hi for t in ticks)
    step = ticks[1] - ticks[0]
    mantissa = step / 10 ** math.floor(math.log10(step))
    assert any(math.isclose(mantissa, m) for m in (1.0, 2.0, 5.0, 10.0)), step
    assert all(math.isclose(b - a, step, rel_tol=1e-9) for a, b in zip(ticks, ticks[1:],
                                                                         strict=False))


def _pixels(png: bytes) -> Image.Image:
    image = Image.open(io.BytesIO(png))
    assert image.format == "PNG" and image.size == (770, 440)
    return image.convert("RGB")


def _near(image: Image.Image, x: float, y: float, colour: str, radius: int = 3) -> bool:
    """Whether a pixel within ``radius`` of (x, y) is close to ``colour``."""
    target = tuple(int(colour[i:i + 2], 16) for i in (1, 3, 5))
    for dx in range(-radius, radius + 1):
        for dy in range(-radius, radius + 1):
            got = image.getpixel((round(x) + dx, round(y) + dy))
            assert isinstance(got, tuple)
            if sum(abs(a - b) for a, b in zip(got, target, strict=True)) < 100:  # resampled
                return True
    return False


def test_each_point_is_drawn_where_the_frame_maps_it() -> None:
    values = [0.0, 10.0, 40.0, 90.0, 160.0]
    png, frame = render(range(5), [Curve("best", values, BLUE, 2.0)], title="t", ylabel="y")
    image = _pixels(png)
    for g, v in enumerate(values):
        assert _near(image, frame.x(g), frame.y(v), BLUE), (g, v)
    assert not _near(image, frame.x(0), frame.y(160.0), BLUE, radius=2)  # nothing off-curve


def test_a_missing_value_leaves_a_gap_and_a_lone_value_is_a_dot() -> None:
    values = [1.0, 1.0, float("nan"), float("nan"), 1.0, float("inf"), 3.0]
    png, frame = render(range(7), [Curve("c", values, RED, 2.0)], title="t", ylabel="y")
    image = _pixels(png)
    assert _near(image, frame.x(0.5), frame.y(1.0), RED)
    assert not _near(image, frame.x(2.5), frame.y(1.0), RED, radius=1)
    assert _near(image, frame.x(4), frame.y(1.0), RED) and _near(image, frame.x(6),
                                                                 frame.y(3.0), RED)


def test_the_right_axis_has_its_own_scale_and_the_threshold_is_dashed() -> None:
    png, frame = render(range(3), [Curve("fitness", [100.0, 150.0, 200.0], BLUE),
                                   Curve("kills", [0.0, 0.5, 0.25], RED, right=True)],
                        title="t", ylabel="y", right_label="kills",
                        threshold=Curve("solved", [120.0], GREEN, 1.0, True))
    image = _pixels(png)
    _, kills_high, _ = nice_ticks(0.0, 0.5)
    kills_low, _, _ = nice_ticks(0.0, 0.5)
    assert _near(image, frame.x(1), frame.y(0.5, (kills_low, kills_high)), RED)
    row = round(frame.y(120.0))
    hits = [_near(image, x, row, GREEN, radius=0) for x in range(int(frame.x(0.2)),
                                                                   int(frame.x(1.8)))]
    assert any(hits) and not all(hits)  # dashes, not a solid line


def test_no_data_still_draws_a_frame(tmp_path: Path) -> None:
    path = curves_png(tmp_path / "f.png", [], [Curve("best", [], BLUE)], title="<&>",
                      ylabel="fitness")
    _pixels(path.read_bytes())
    frame = Frame((0.0, 0.0, 10.0, 10.0), (0.0, 1.0), (0.0, 2.0))
    assert (frame.x(0.5), frame.y(2.0)) == (5.0, 0.0)


def test_the_figure_module_does_not_import_matplotlib(tmp_path: Path) -> None:
    code = ("import sys; from dtcc.curves import BLUE, Curve, curves_png; "
            f"curves_png({str(tmp_path / 'f.png')!r}, [0, 1], [Curve('a', [1.0, 2.0], BLUE)], "
            "title='t', ylabel='y'); print('matplotlib' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, timeout=120)
    assert done.stdout.strip() == "False"


def test_the_best_legend_corner_keeps_the_curves_visible() -> None:
    """A curve through the lower right and upper left: the legend goes elsewhere."""
    values = [0.0, 0.0, 0.0, 10.0, 10.0, 10.0]
    png, frame = render(range(6), [Curve("c", [10.0 - v for v in values], BLUE, 2.0)],
                        title="t", ylabel="y")
    image = _pixels(png)
    for g in range(6):  # no point of the curve is hidden under the legend
        assert _near(image, frame.x(g), frame.y(10.0 - values[g]), BLUE), g


def test_extreme_values_are_drawn_without_overflow() -> None:
    """A span wider than the largest float still gives a figure (values clipped)."""
    png, frame = render(range(3), [Curve("c", [1e308, -1e308, 0.0], BLUE)], title="t",
                        ylabel="y")
    _pixels(png)
    assert math.isfinite(frame.y_range[1] - frame.y_range[0])
