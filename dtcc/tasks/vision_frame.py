"""The vision stage's fixed geometry: the ALE frame, the kernel window, the resize index.

Shared by the stage's definition (``dtcc.tasks.vision_stage``) and its training face
(``dtcc.tasks.vision_scan``), so neither imports the other at run time.
"""

from __future__ import annotations

from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

__all__ = ["CHANNELS", "FRAME_COLS", "FRAME_ROWS", "KERNEL", "Q_LIMIT", "SCALE", "TAPS",
           "WEIGHT_LIMIT", "first_maxima", "source_index"]

KERNEL: Final = 5
CHANNELS: Final = 3
TAPS: Final = KERNEL * KERNEL * CHANNELS
SCALE: Final = 4096
"""A stored kernel integer ``q`` is the weight ``q / SCALE``."""
WEIGHT_LIMIT: Final = 8.0
Q_LIMIT: Final = int(WEIGHT_LIMIT * SCALE)
FRAME_ROWS: Final = 210
FRAME_COLS: Final = 160


def source_index(size: int, extent: int) -> list[int]:
    """Nearest-neighbour source index of each of ``size`` outputs over ``extent`` inputs."""
    return [((2 * i + 1) * extent) // (2 * size) for i in range(size)]


def first_maxima(response: NDArray[Any], out: int) -> tuple[int, ...]:
    """Per kernel: column and row of the first maximum in row-major order."""
    found: list[int] = []
    for best in np.argmax(response, axis=1).tolist():
        found += [best % out, best // out]
    return tuple(found)
