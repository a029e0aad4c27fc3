"""A run's curves over generations as a PNG, drawn with Pillow.

Every run ends with one of these figures (fitness per generation, thesis Figures 3.2–3.7,
5.5 and 6.3). matplotlib's import alone cost 0.8 s of CPU here, a fifth of a quick native
CartPole run, for a figure that is a few lines on a grid. Pillow (which matplotlib itself
depends on) imports in 0.03 s. The figure is drawn at twice its size and scaled down,
which smooths the lines and the text. The font is the DejaVu Sans that matplotlib ships,
if it is found, else Pillow's own. The review and analysis figures (decision regions,
noise, Pareto fronts, action values) stay with matplotlib in ``dtcc.plots``.
"""

from __future__ import annotations

import importlib.util
import io
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Final, Literal

from dtcc.artifacts import write_bytes

__all__ = ["BLUE", "CYAN", "GREEN", "GREY", "ORANGE", "RED", "Curve", "Frame", "curves_png",
           "nice_ticks", "render"]

BLUE, ORANGE, GREEN, RED = "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"
CYAN, GREY = "#17becf", "#7f7f7f"
Corner = Literal["best", "lower right", "upper left", "lower left", "upper right"]
_CORNERS: Final[tuple[Corner, ...]] = ("lower right", "upper left", "lower left", "upper right")

_SIZE: Final = (770, 440)  # the 7 x 4 inches at 110 dpi of the earlier matplotlib figures
_SCALE: Final = 2  # drawn at twice the size, then scaled down (antialiasing)
_MARGINS: Final = (72, 36, 22, 52)  # left, top, right (no right axis), bottom
_RIGHT_AXIS: Final = 72
_DASH: Final = (7.0, 4.0)
_LIMIT: Final = 1e300  # values are clipped to ±this, so an axis span stays finite


@dataclass(frozen=True)
class Curve:
    """One line of the figure; non-finite values leave a gap in it.

    ``right`` draws it against a second y axis on the right (its own scale).
    """

    label: str
    values: Sequence[float]
    colour: str
    width: float = 1.5
    dashed: bool = False
    right: bool = False


def nice_ticks(low: float, high: float, target: int = 7) -> tuple[float, float, list[float]]:
    """An axis range around [low, high] (5 % margins) and ticks at 1, 2 or 5 × 10^k steps."""
    if not (math.isfinite(low) and math.isfinite(high)):
        low, high = 0.0, 1.0
    if high < low:
        low, high = high, low
    if high - low <= 1e-12 * max(1.0, abs(low), abs(high)):
        pad = max(abs(low) * 0.05, 0.5)
        low, high = low - pad, high + pad
    margin = (high - low) * 0.05
    low, high = low - margin, high + margin
    raw = (high - low) / max(target - 1, 1)
    power = 10.0 ** math.floor(math.log10(raw))
    step = min((m * power for m in (1.0, 2.0, 5.0, 10.0)),
               key=lambda s: abs((high - low) / s - (target - 1)))
    first = math.ceil(low / step - 1e-9)
    ticks = [k * step for k in range(first, math.floor(high / step + 1e-9) + 1)]
    return low, high, [0.0 if abs(t) < step * 1e-9 else t for t in ticks]


def _label(value: float, ticks: Sequence[float]) -> str:
    """A tick label with as many decimals as the step needs (none for whole steps)."""
    step = abs(ticks[1] - ticks[0]) if len(ticks) > 1 else 1.0
    decimals = max(0, -math.floor(math.log10(step) + 1e-9)) if step < 1 else 0
    text = f"{value:.{decimals}f}"
    return "0" if text.strip("-0.") == "" else text


@dataclass(frozen=True)
class Frame:
    """Where data lands in the output image: the plot box and the axes' ranges (pixels)."""

    box: tuple[float, float, float, float]  # left, top, right, bottom
    x_range: tuple[float, float]
    y_range: tuple[float, float]

    def x(self, value: float) -> float:
        """The pixel column of an x value."""
        left, _, right, _ = self.box
        low, high = self.x_range
        return left + (value - low) / (high - low) * (right - left)

    def y(self, value: float, y_range: tuple[float, float] | None = None) -> float:
        """The pixel row of a y value (of the right axis when its range is given)."""
        _, top, _, bottom = self.box
        low, high = y_range or self.y_range
        return bottom - (value - low) / (high - low) * (bottom - top)


def _clipped(value: float) -> float:
    return min(max(float(value), -_LIMIT), _LIMIT)


def _finite(values: Sequence[float]) -> list[float]:
    """The finite values, clipped to ±``_LIMIT`` (non-finite ones are gaps)."""
    return [_clipped(v) for v in values if math.isfinite(float(v))]


def _range(curves: Sequence[Curve], extra: Sequence[float] = ()) -> tuple[
        float, float, list[float]]:
    found = [v for c in curves for v in _finite(c.values)] + list(extra)
    return nice_ticks(min(found), max(found)) if found else nice_ticks(0.0, 1.0)


@lru_cache(maxsize=8)
def _font(size: int) -> Any:
    """DejaVu Sans from matplotlib's data (found without importing it), else Pillow's."""
    from PIL import ImageFont

    spec = importlib.util.find_spec("matplotlib")
    for folder in (spec.submodule_search_locations or []) if spec else []:
        path = os.path.join(folder, "mpl-data", "fonts", "ttf", "DejaVuSans.ttf")
        if os.path.isfile(path):
            return ImageFont.truetype(path, size)
    return ImageFont.load_default(size)


class _Canvas:
    """A supersampled RGB image and the primitives the figure needs, in output pixels."""

    def __init__(self, size: tuple[int, int]) -> None:
        from PIL import Image, ImageDraw

        self.image = Image.new("RGB", (size[0] * _SCALE, size[1] * _SCALE), "white")
        self.draw = ImageDraw.Draw(self.image)

    def line(self, points: Sequence[tuple[float, float]], colour: str, width: float,
             dashed: bool = False) -> None:
        scaled = [(x * _SCALE, y * _SCALE) for x, y in points]
        pixels = max(1, round(width * _SCALE))
        if len(scaled) == 1:
            (x, y), r = scaled[0], pixels
            self.draw.ellipse((x - r, y - r, x + r, y + r), fill=colour)
        elif dashed:
            for piece in _dashes(scaled, _DASH[0] * _SCALE, _DASH[1] * _SCALE):
                self.draw.line(piece, fill=colour, width=pixels)
        else:
            self.draw.line(scaled, fill=colour, width=pixels, joint="curve")

    def rectangle(self, box: tuple[float, float, float, float], outline: str,
                  fill: str | None = None) -> None:
        self.draw.rectangle(tuple(v * _SCALE for v in box), outline=outline, fill=fill,
                            width=_SCALE)

    def text(self, at: tuple[float, float], text: str, size: int,
             anchor: str = "mm", rotate: bool = False) -> None:
        """Text at an output-pixel point (Pillow anchors: "mm" centre, "rm" right-middle)."""
        font = _font(size * _SCALE)
        x, y = at[0] * _SCALE, at[1] * _SCALE
        if not rotate:
            self.draw.text((x, y), text, fill="black", font=font, anchor=anchor)
            return
        from PIL import Image, ImageDraw

        left, top, right, bottom = font.getbbox(text)
        label = Image.new("L", (right - left + 4, bottom - top + 4), 0)
        ImageDraw.Draw(label).text((2 - left, 2 - top), text, fill=255, font=font)
        label = label.rotate(90, expand=True)
        self.image.paste("black", (round(x - label.width / 2), round(y - label.height / 2)),
                         label)

    def png(self, size: tuple[int, int]) -> bytes:
        from PIL import Image

        buffer = io.BytesIO()
        self.image.resize(size, Image.Resampling.LANCZOS).save(buffer, format="PNG")
        return buffer.getvalue()


def _dashes(points: Sequence[tuple[float, float]], on: float, off: float
            ) -> list[list[tuple[float, float]]]:
    """The drawn pieces of a polyline dashed ``on`` / ``off`` along its length."""
    pieces: list[list[tuple[float, float]]] = []
    drawing, left, current = True, on, [points[0]]
    for (x0, y0), (x1, y1) in zip(points, points[1:], strict=False):
        length, done = math.hypot(x1 - x0, y1 - y0), 0.0
        while length - done > left:
            done += left
            t = done / length
            point = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t)
            if drawing:
                pieces.append([*current, point])
            drawing, left, current = not drawing, (on if not drawing else off), [point]
        left -= length - done
        if drawing:
            current.append((x1, y1))
    if drawing and len(current) > 1:
        pieces.append(current)
    return pieces


def _segments(frame: Frame, xs: Sequence[float], curve: Curve,
              y_range: tuple[float, float] | None) -> list[list[tuple[float, float]]]:
    """The curve's runs of finite values as pixel polylines."""
    runs: list[list[tuple[float, float]]] = [[]]
    for x, v in zip(xs, curve.values, strict=True):
        if math.isfinite(float(v)):
            runs[-1].append((frame.x(x), frame.y(_clipped(v), y_range)))
        elif runs[-1]:
            runs.append([])
    return [r for r in runs if r]


def _axes(canvas: _Canvas, frame: Frame, x_ticks: Sequence[float], y_ticks: Sequence[float],
          right: tuple[tuple[float, float], Sequence[float]] | None) -> None:
    """Grid, frame and tick labels."""
    left, top, right_edge, bottom = frame.box
    for t in x_ticks:
        canvas.line([(frame.x(t), top), (frame.x(t), bottom)], "#e6e6e6", 0.8)
        canvas.text((frame.x(t), bottom + 14), _label(t, x_ticks), 10)
    for t in y_ticks:
        canvas.line([(left, frame.y(t)), (right_edge, frame.y(t))], "#e6e6e6", 0.8)
        canvas.text((left - 6, frame.y(t)), _label(t, y_ticks), 10, anchor="rm")
    if right is not None:
        y_range, ticks = right
        for t in ticks:
            canvas.text((right_edge + 6, frame.y(t, y_range)), _label(t, ticks), 10,
                        anchor="lm")
    canvas.rectangle(frame.box, "black")


def _legend_box(frame: Frame, entries: Sequence[Curve], corner: Corner
                ) -> tuple[float, float, float, float]:
    """Where a legend of ``entries`` sits in ``corner`` of the plot."""
    font = _font(10 * _SCALE)
    width = max(font.getlength(c.label) for c in entries) / _SCALE + 44
    height = 18 * len(entries) + 8
    left, top, right, bottom = frame.box
    x = right - width - 8 if corner.endswith("right") else left + 8
    y = bottom - height - 8 if corner.startswith("lower") else top + 8
    return x, y, x + width, y + height


def _covered(box: tuple[float, float, float, float],
             runs: Sequence[Sequence[tuple[float, float]]]) -> int:
    """How many points of the drawn lines (vertices and midpoints) fall in ``box``."""
    x0, y0, x1, y1 = box
    points = [p for run in runs for p in run]
    points += [((a[0] + b[0]) / 2, (a[1] + b[1]) / 2) for run in runs
               for a, b in zip(run, run[1:], strict=False)]
    return sum(1 for x, y in points if x0 <= x <= x1 and y0 <= y <= y1)


def _legend(canvas: _Canvas, frame: Frame, entries: Sequence[Curve], corner: Corner,
            runs: Sequence[Sequence[tuple[float, float]]]) -> None:
    """A boxed legend of line samples and labels; ``"best"``: the corner hiding least."""
    if not entries:
        return
    corners = _CORNERS if corner == "best" else (corner,)
    box = min((_legend_box(frame, entries, c) for c in corners),
              key=lambda b: _covered(b, runs))  # ties: the first corner
    x, y = box[0], box[1]
    canvas.rectangle(box, "#cccccc", fill="white")
    for i, curve in enumerate(entries):
        row = y + 13 + 18 * i
        canvas.line([(x + 8, row), (x + 32, row)], curve.colour, curve.width, curve.dashed)
        canvas.text((x + 38, row), curve.label, 10, anchor="lm")


def curves_png(path: str | os.PathLike[str], generations: Sequence[int],
               curves: Sequence[Curve], *, title: str, ylabel: str,
               right_label: str | None = None, threshold: Curve | None = None,
               legend: Corner = "best") -> Path:
    """Draw ``curves`` over ``generations`` and write the PNG by the artefacts' rules.

    ``threshold`` is a horizontal line at its one value (a task's "solved" score);
    ``legend`` is a corner, or ``"best"``: the one that hides the fewest drawn points.
    """
    png, _ = render(generations, curves, title=title, ylabel=ylabel, right_label=right_label,
                    threshold=threshold, legend=legend)
    return write_bytes(path, png)


def render(generations: Sequence[int], curves: Sequence[Curve], *, title: str, ylabel: str,
           right_label: str | None = None, threshold: Curve | None = None,
           legend: Corner = "best") -> tuple[bytes, Frame]:
    """The PNG bytes of ``curves_png`` and the frame its data was drawn in."""
    lefts = [c for c in curves if not c.right]
    rights = [c for c in curves if c.right]
    limit = _finite(threshold.values[:1]) if threshold is not None else []
    y_low, y_high, y_ticks = _range(lefts, limit)
    gens = [float(g) for g in generations] or [0.0]
    x_low, x_high, x_ticks = nice_ticks(min(gens), max(gens), 8)
    if x_ticks and len(x_ticks) > 1 and x_ticks[1] - x_ticks[0] < 1:  # whole generations
        x_ticks = [float(t) for t in range(math.ceil(x_low), math.floor(x_high) + 1)]
    margin_l, margin_t, margin_r, margin_b = _MARGINS
    right_space = _RIGHT_AXIS if rights or right_label else margin_r
    box = (margin_l, margin_t, _SIZE[0] - right_space, _SIZE[1] - margin_b)
    frame = Frame(box, (x_low, x_high), (y_low, y_high))
    canvas = _Canvas(_SIZE)
    right_axis = None
    if rights:
        r_low, r_high, r_ticks = _range(rights)
        right_axis = ((r_low, r_high), r_ticks)
    _axes(canvas, frame, x_ticks, y_ticks, right_axis)
    if threshold is not None and limit:
        y = frame.y(limit[0])
        canvas.line([(box[0], y), (box[2], y)], threshold.colour, threshold.width, True)
    drawn = []
    for curve in [*lefts, *rights]:
        scale = right_axis[0] if curve.right and right_axis is not None else None
        for run in _segments(frame, generations, curve, scale):
            canvas.line(run, curve.colour, curve.width, curve.dashed)
            drawn.append(run)
    entries = [*curves, *([threshold] if threshold is not None and limit else [])]
    _legend(canvas, frame, entries, legend, drawn)
    canvas.text(((box[0] + box[2]) / 2, margin_t / 2), title, 12)
    canvas.text(((box[0] + box[2]) / 2, _SIZE[1] - 16), "generation", 11)
    canvas.text((16, (box[1] + box[3]) / 2), ylabel, 11, rotate=True)
    if right_label:
        canvas.text((_SIZE[0] - 14, (box[1] + box[3]) / 2), right_label, 11, rotate=True)
    return canvas.png(_SIZE), frame
