"""The vision feature stage (thesis Algorithm 5): raw frame -> 2k integer coordinates.

One definition, used in training, at test and by every emitted artefact:

1. **Crop**: drop the top ``crop_top`` = 35 rows (the score bar): 175 x 160 x 3 remain.
2. **Resize** to ``size`` x ``size`` = 96 x 96 by nearest neighbour at pixel centres:
   output row ``i`` reads cropped row ``((2i + 1) * 175) // (2 * 96)``, output column ``j``
   reads column ``((2j + 1) * 160) // (2 * 96)`` (integer arithmetic, so every target picks
   the same pixels; every source gap is at most one pixel, so a 2-pixel ball survives).
3. **Scale** to [0, 1] (value / 255) and correlate each 5 x 5 x 3 kernel with "valid"
   borders, summing over the channels: a 92 x 92 response.
4. **Argmax**: the first maximum in row-major order; the tree reads its column ``x`` and
   row ``y`` (0..91) as ``kernel{i}_x``, ``kernel{i}_y``.

Exactness: a kernel is stored as integers ``q`` with weight ``q / 4096`` (the CMA-ES genome,
clipped to [-8, 8], rounded to the nearest multiple of 1/4096, half to even). The response
is then ``sum(q * v) / (4096 * 255)`` over integer pixels ``v``, and its argmax is that of the
integer numerator, whose magnitude stays below 75 * 255 * 32768 < 2**31. So numpy (float64
sums of integers below 2**53 are exact in any order), pure Python ints and C ``long`` all
compute the same integers and find the same argmax, with no floating-point rounding at all.

Speed: the numpy scanner subtracts a background colour ``b`` first. Every valid window
holds all 75 taps, so ``sum(q * (v - b))`` differs from ``sum(q * v)`` by the same constant
at every position, and the argmax is unchanged for *any* ``b``; with ``b`` the frame's most
common colour only the few non-background pixels contribute, scattered with one
``bincount`` per kernel (``dtcc.tasks.vision_scan``, with its numba loop in
``dtcc.tasks.vision_kernel``); ``coordinates`` here is the plain 75-tap definition, the
reference every face and every emitted artefact is held to.

The stage is registered as the parameterised feature stage ``vision``
(``dtcc.tasks.stages``): a policy file's ``stage`` object is its parameters.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import DtccError
from dtcc.ir.program import InputSpec
from dtcc.tasks.vision_frame import (
    CHANNELS,
    FRAME_COLS,
    FRAME_ROWS,
    KERNEL,
    Q_LIMIT,
    SCALE,
    TAPS,
    WEIGHT_LIMIT,
    first_maxima,
    source_index,
)

if TYPE_CHECKING:
    from dtcc.tasks.vision_scan import Scanner

__all__ = ["CHANNELS", "FRAME_COLS", "FRAME_ROWS", "KERNEL", "Q_LIMIT", "SCALE", "TAPS",
           "WEIGHT_LIMIT", "VisionStage", "quantise", "source_index"]

Ints = NDArray[np.int64]


def quantise(genome: Sequence[float] | NDArray[np.float64], k: int) -> Ints:
    """CMA-ES genome (k kernels concatenated, each dy, dx, channel) -> integer kernels."""
    w = np.clip(np.asarray(genome, dtype=np.float64), -WEIGHT_LIMIT, WEIGHT_LIMIT)
    if w.shape != (k * TAPS,):
        raise DtccError("vision", f"a genome of {k} kernels has {k * TAPS} numbers, "
                                  f"got shape {w.shape}")
    return np.rint(w * SCALE).astype(np.int64).reshape(k, KERNEL, KERNEL, CHANNELS)


@dataclass(frozen=True)
class VisionStage:
    """k integer kernels plus the fixed preprocessing; see the module docstring."""

    kernels: Ints
    crop_top: int = 35
    size: int = 96
    _pixels: NDArray[np.intp] = field(init=False, repr=False, compare=False)
    _taps: NDArray[np.float64] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        q = self.kernels
        if q.ndim != 4 or q.shape[1:] != (KERNEL, KERNEL, CHANNELS) or q.shape[0] < 1:
            raise DtccError("stage.kernels", f"expected k x 5 x 5 x 3 integers, got {q.shape}")
        if np.abs(q).max() > Q_LIMIT:
            raise DtccError("stage.kernels", f"a kernel integer exceeds {Q_LIMIT}")
        if not (0 <= self.crop_top < FRAME_ROWS and KERNEL <= self.size <= 512):
            raise DtccError("stage", f"crop_top {self.crop_top} or size {self.size} out of range")
        rows = np.asarray(source_index(self.size, FRAME_ROWS - self.crop_top)) + self.crop_top
        cols = np.asarray(source_index(self.size, FRAME_COLS))
        cells = (rows[:, None] * FRAME_COLS + cols[None, :])[:, :, None] * CHANNELS
        object.__setattr__(self, "_pixels", cells + np.arange(CHANNELS))
        taps = q.reshape(q.shape[0], KERNEL * KERNEL, CHANNELS).astype(np.float64)
        object.__setattr__(self, "_taps", taps)

    @property
    def k(self) -> int:
        """Number of kernels."""
        return int(self.kernels.shape[0])

    @property
    def out(self) -> int:
        """Side of the valid response (92 for 96 and 5 x 5 kernels)."""
        return self.size - KERNEL + 1

    def inputs(self) -> tuple[InputSpec, ...]:
        """The tree's inputs: ``kernel{i}_x`` and ``kernel{i}_y`` for each kernel."""
        high = float(self.out - 1)
        return tuple(InputSpec(f"kernel{i}_{axis}", f"{axis} of kernel {i}'s best match",
                               "px", 0.0, high) for i in range(self.k) for axis in "xy")

    def preprocess(self, frame: NDArray[np.uint8]) -> NDArray[np.uint8]:
        """Crop and resize: ``size`` x ``size`` x 3 integer pixels."""
        if frame.shape != (FRAME_ROWS, FRAME_COLS, CHANNELS):
            raise DtccError("frame", f"expected 210 x 160 x 3, got {frame.shape}")
        pixels: NDArray[np.intp] = self._pixels
        out: NDArray[np.uint8] = np.take(np.ascontiguousarray(frame).reshape(-1), pixels)
        return out

    def response(self, image: NDArray[np.uint8]) -> Ints:
        """The definition itself: all 75 taps of a preprocessed image, integer sums."""
        img = image.astype(np.int64)
        out = self.out
        response = np.zeros((self.k, out, out), dtype=np.int64)
        for dy in range(KERNEL):
            for dx in range(KERNEL):
                for c in range(CHANNELS):
                    response += (self.kernels[:, dy, dx, c, None, None]
                                 * img[None, dy:dy + out, dx:dx + out, c])
        return response

    def coordinates(self, frame: NDArray[np.uint8]) -> tuple[int, ...]:
        """``(x0, y0, x1, y1, ...)`` of each kernel's first maximum, by the definition."""
        response = self.response(self.preprocess(frame))
        return first_maxima(response.reshape(self.k, -1), self.out)

    def scanner(self, background: NDArray[np.uint8]) -> Scanner:
        """A fast evaluator of this stage around a background frame (the training face)."""
        from dtcc.tasks.vision_scan import Scanner  # numba, where installed: only when used

        return Scanner(self, self.preprocess(background))

    def to_json(self) -> dict[str, Any]:
        """The policy file's ``stage`` object."""
        return {"kind": "vision", "crop_top": self.crop_top, "size": self.size,
                "scale": SCALE, "kernels": [[int(v) for v in kernel.reshape(-1)]
                                            for kernel in self.kernels]}

    @staticmethod
    def from_json(data: dict[str, Any]) -> VisionStage:
        """Inverse of ``to_json`` (``dtcc.policy_schema`` checked the types already)."""
        kernels = data["kernels"]
        if any(len(kernel) != TAPS for kernel in kernels):
            raise DtccError("stage.kernels", f"each kernel must hold {TAPS} integers "
                                             "(5 x 5 x 3, row, column, channel order)")
        if int(data.get("scale", SCALE)) != SCALE:
            raise DtccError("stage.scale", f"must be {SCALE}")
        q = np.asarray(kernels, dtype=np.int64).reshape(len(kernels), KERNEL, KERNEL, CHANNELS)
        return VisionStage(q, int(data.get("crop_top", 35)), int(data.get("size", 96)))
