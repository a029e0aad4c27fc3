"""The vision feature stage as the vision kind uses it (defined in ``dtcc.tasks``).

The definition and reference are ``dtcc.tasks.vision_stage``, the training face (the
scanner and its numba loop) ``dtcc.tasks.vision_scan``; the stage is registered for the
emitters and the policy loader as ``vision`` in ``dtcc.tasks.stages``.
"""

from __future__ import annotations

from dtcc.tasks.vision_scan import Scanner
from dtcc.tasks.vision_stage import (
    CHANNELS,
    FRAME_COLS,
    FRAME_ROWS,
    KERNEL,
    SCALE,
    TAPS,
    WEIGHT_LIMIT,
    VisionStage,
    quantise,
    source_index,
)

__all__ = ["CHANNELS", "FRAME_COLS", "FRAME_ROWS", "KERNEL", "SCALE", "TAPS", "WEIGHT_LIMIT",
           "Scanner", "VisionStage", "quantise", "source_index"]
