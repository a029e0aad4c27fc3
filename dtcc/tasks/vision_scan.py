"""The vision stage's training face: ``coordinates`` fast, exactly as the definition.

``dtcc.tasks.vision_stage`` defines the stage (the 75-tap integer correlation); a training
episode calls the stage once per frame, so this scanner computes the same coordinates from
the few pixels that changed: with numba (the ``atari`` extra brings it) one compiled loop,
``dtcc.tasks.vision_kernel``, else numpy array operations around a background frame.
``tests/kinds/vision/test_stage.py`` holds every face to the definition frame by frame.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import DtccError
from dtcc.tasks.vision_frame import (
    CHANNELS,
    FRAME_COLS,
    FRAME_ROWS,
    KERNEL,
    first_maxima,
    source_index,
)

if TYPE_CHECKING:
    from dtcc.tasks.vision_stage import VisionStage

__all__ = ["Scanner"]


class Scanner:
    """``coordinates`` of one stage, fast: the response of ``B`` once, then sparse changes.

    ``conv(v) = conv(B) + conv(v - B)`` holds exactly in integers for any image ``B``. The
    numpy face takes ``B`` a frame of the same game (``background``), so ``v - B`` is zero
    except where objects moved and each frame costs one scatter of its few changed pixels
    (``bincount``: float64 sums of integers below 2**53, exact in any order); when more
    than an eighth of the pixels changed (a new scene), that frame becomes ``B``. The
    compiled face (``dtcc.tasks.vision_kernel``) takes ``B`` the previous frame, starting
    from an all-zero image.
    """

    def __init__(self, stage: VisionStage, background: NDArray[np.uint8]) -> None:
        self.stage = stage
        self._first: NDArray[np.uint8] | None = background  # numpy state: built on first use
        cells = stage.k * stage.out * stage.out
        self._rows = np.asarray(source_index(stage.size, FRAME_ROWS - stage.crop_top),
                                dtype=np.int64) + stage.crop_top
        self._cols = np.asarray(source_index(stage.size, FRAME_COLS), dtype=np.int64)
        self._kernels = np.ascontiguousarray(stage.kernels, dtype=np.int64)
        # The compiled loop's state: the last image and its response, from all zeros.
        self._image = np.zeros((stage.size, stage.size, CHANNELS), dtype=np.uint8)
        self._response = np.zeros((stage.k, cells // stage.k), dtype=np.int64)
        self._coords = np.zeros(2 * stage.k, dtype=np.int64)
        self._where = np.zeros(stage.size * stage.size, dtype=np.int64)
        self._changed = -1
        taps = stage._taps  # (k, 25, 3)
        self.taps_t = np.ascontiguousarray(taps.transpose(0, 2, 1))  # (k, 3, 25)
        self.targets = _targets(stage.size, stage.out)
        self.offsets = (np.arange(stage.k) * stage.out * stage.out)[:, None]
        self.rebase_at = stage.size * stage.size // 8

    def _rebase(self, background: NDArray[np.uint8]) -> None:
        self.background = background.reshape(-1, CHANNELS)
        self.background16 = self.background.astype(np.int16)
        self.base = self.stage.response(background).reshape(self.stage.k, -1).astype(
            np.float64)

    def coordinates(self, frame: NDArray[np.uint8]) -> tuple[int, ...]:
        """The same coordinates as ``VisionStage.coordinates``, exactly.

        With numba installed (the ``atari`` extra brings it) one compiled loop does the
        work, updating from the previous frame (``dtcc.tasks.vision_kernel``); else the
        array operations of ``numpy_coordinates``, around the background.
        """
        if _SCAN is None:
            return self.numpy_coordinates(frame)
        if frame.shape != (FRAME_ROWS, FRAME_COLS, CHANNELS):
            raise DtccError("frame", f"expected 210 x 160 x 3, got {frame.shape}")
        self._changed = _SCAN(frame, self._rows, self._cols, self._kernels, self._image,
                              self._response, self._coords, self._where)
        return tuple(self._coords.tolist())

    def changes(self) -> tuple[NDArray[np.int64], NDArray[np.uint8]] | None:
        """The preprocessed pixels the last ``coordinates`` call saw change, and their values.

        Indices are ``y * size + x``; values ``(n, 3)``. None where the compiled loop did
        not run (no numba, or no frame yet): the caller then finds the changes itself.
        """
        if self._changed < 0:
            return None
        where = self._where[:self._changed]
        return where, self._image.reshape(-1, CHANNELS)[where]

    def numpy_coordinates(self, frame: NDArray[np.uint8]) -> tuple[int, ...]:
        """``coordinates`` by numpy array operations (no numba needed)."""
        self._changed = -1
        if self._first is not None:
            self._rebase(self._first)
            self._first = None
        stage = self.stage
        image = stage.preprocess(frame)
        img = image.reshape(-1, CHANNELS)
        ne = img != self.background
        nz = np.flatnonzero(ne[:, 0] | ne[:, 1] | ne[:, 2])
        out = stage.out
        if nz.size == 0:
            return first_maxima(self.base, out)
        if nz.size > self.rebase_at:  # the scene changed: this frame is the new background
            self._rebase(image)
            return first_maxima(self.base, out)
        d = (img[nz].astype(np.int16) - self.background16[nz]).astype(np.float64)
        index = self.targets[nz].reshape(-1)  # output position of each (pixel, tap), -1 out
        valid = np.flatnonzero(index >= 0)
        weights = (d @ self.taps_t).reshape(stage.k, -1)  # (k, n * 25) exact integers
        cells = out * out
        at = (index[valid][None, :] + self.offsets).reshape(-1)
        response = np.bincount(at, weights=weights[:, valid].reshape(-1),
                               minlength=stage.k * cells).reshape(stage.k, cells) + self.base
        return first_maxima(response, out)


try:
    from dtcc.tasks.vision_kernel import scan as _SCAN
except ImportError:  # numba absent: the numpy scanner
    _SCAN = None


@functools.lru_cache(maxsize=4)
def _targets(size: int, out: int) -> NDArray[np.intp]:
    """For each image pixel and tap (dy, dx): the window it falls in, or -1 (outside)."""
    y, x = np.divmod(np.arange(size * size), size)
    dy, dx = np.divmod(np.arange(KERNEL * KERNEL), KERNEL)
    oy, ox = y[:, None] - dy[None, :], x[:, None] - dx[None, :]
    inside = (oy >= 0) & (oy < out) & (ox >= 0) & (ox < out)
    return np.where(inside, oy * out + ox, -1)
