"""``Scanner.coordinates`` as one numba loop over a frame (needs numba).

The numpy scanner makes a dozen array operations per frame (gather, compare, index, matrix
product, ``bincount``, argmax), each paying numpy's call cost, so the stage cost as much as
ALE's own step. This loop keeps the last preprocessed image and its integer response and,
per frame, adds ``q · (v_new − v_old)`` for each pixel that changed since the previous
frame only (correlation is linear, so the response stays exactly that of the current image:
integers, int64), then takes each kernel's first maximum in row-major order. Consecutive
frames differ in a few moving edges, so no background or rebasing is needed; the first
frame of an episode is the change from an all-zero image. ``tests/kinds/vision`` compares
it with ``VisionStage.coordinates`` frame by frame.
"""

from __future__ import annotations

from typing import Any

from dtcc.jit import njit

__all__ = ["sample_changes", "scan"]


@njit(cache=True)
def _scatter(d0: int, d1: int, d2: int, y: int, x: int, kernels: Any, out: int,
             response: Any) -> None:
    """Add one pixel's change, through every tap that sees it, to ``response``."""
    for dy in range(5):
        oy = y - dy
        if oy < 0 or oy >= out:
            continue
        for dx in range(5):
            ox = x - dx
            if ox < 0 or ox >= out:
                continue
            cell = oy * out + ox
            for k in range(kernels.shape[0]):
                response[k, cell] += (kernels[k, dy, dx, 0] * d0 + kernels[k, dy, dx, 1] * d1
                                      + kernels[k, dy, dx, 2] * d2)


@njit(cache=True)
def scan(frame: Any, rows: Any, cols: Any, kernels: Any, image: Any, response: Any,
         coords: Any, where: Any) -> int:
    """Bring ``image``/``response`` to ``frame`` (210 x 160 x 3 uint8); coordinates too.

    ``rows``/``cols`` are the frame rows and columns the preprocessed image reads
    (``VisionStage``'s crop and resize); ``image`` is that image, ``size`` x ``size`` x 3,
    and ``response`` its ``(k, out * out)`` int64 correlation. Returns how many pixels
    changed, their indices ``y * size + x`` in ``where`` (``size * size`` of room: prefix
    sharing records them); with none, ``coords`` already hold the answer.
    """
    size = rows.size
    out, changed = size - 4, 0
    for y in range(size):
        r = rows[y]
        for x in range(size):
            c = cols[x]
            d0 = int(frame[r, c, 0]) - int(image[y, x, 0])
            d1 = int(frame[r, c, 1]) - int(image[y, x, 1])
            d2 = int(frame[r, c, 2]) - int(image[y, x, 2])
            if d0 == 0 and d1 == 0 and d2 == 0:
                continue
            image[y, x, 0], image[y, x, 1], image[y, x, 2] = (
                frame[r, c, 0], frame[r, c, 1], frame[r, c, 2])
            where[changed] = y * size + x
            changed += 1
            _scatter(d0, d1, d2, y, x, kernels, out, response)
    if changed == 0:
        return 0
    for k in range(kernels.shape[0]):
        where = _first_max(response[k])
        coords[2 * k], coords[2 * k + 1] = where % out, where // out
    return changed


@njit(cache=True)
def _first_max(values: Any) -> int:
    """Index of the first maximum: the maximum first (a loop LLVM vectorises), then where."""
    best = values[0]
    for v in values:
        best = max(best, v)
    for i in range(values.size):
        if values[i] == best:
            return i
    return 0



@njit(cache=True)
def sample_changes(frame: Any, rows: Any, cols: Any, sample: Any, where: Any) -> int:
    """Bring ``sample`` to ``frame`` at the pixels a stage reads; the changed ones to ``where``.

    ``frame`` is 210 x 160 x 3 uint8, ``rows``/``cols`` the frame rows and columns the
    preprocessed image reads (as in ``scan``), ``sample`` that image (updated in place) and
    ``where`` room for ``rows.size * cols.size`` pixel indices ``y * cols.size + x``;
    returns how many changed (prefix sharing records them, ``dtcc.kinds.vision.prefix``).
    """
    n = 0
    for y in range(rows.size):
        r = rows[y]
        for x in range(cols.size):
            c = cols[x]
            if (frame[r, c, 0] != sample[y, x, 0] or frame[r, c, 1] != sample[y, x, 1]
                    or frame[r, c, 2] != sample[y, x, 2]):
                sample[y, x, 0], sample[y, x, 1], sample[y, x, 2] = (
                    frame[r, c, 0], frame[r, c, 1], frame[r, c, 2])
                where[n] = y * cols.size + x
                n += 1
    return n
