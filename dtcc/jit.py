"""numba's ``njit`` for dtcc's kernels, loaded without numba's scipy start-up probe.

The first time numba compiles or loads a cached function it imports
``numba.np.arraymath``, which imports ``scipy.linalg.cython_blas`` only to learn whether
BLAS exists. That import cost 0.3 s of CPU here, a tenth of a quick native run, and no dtcc
kernel calls BLAS. So this module imports ``numba.np.arraymath`` once while that scipy
module is hidden. numba then records "no BLAS" for exactly one purpose: ``np.correlate``
and ``np.convolve`` in compiled code use a plain loop. ``np.dot`` and ``np.linalg`` still
import scipy when they are first compiled, so they keep working in the same process.
If scipy's BLAS module is already loaded, nothing is hidden.

Every dtcc module that compiles with numba imports ``njit`` from here, so this runs before
numba's first compilation in a dtcc process.
"""

from __future__ import annotations

import sys
from typing import Final

__all__ = ["njit"]

_PROBED: Final = "scipy.linalg.cython_blas"


def _import_arraymath_without_probe() -> None:
    """Import ``numba.np.arraymath`` with scipy's BLAS module hidden, then unhide it."""
    if "numba.np.arraymath" in sys.modules or _PROBED in sys.modules:
        return
    sys.modules[_PROBED] = None  # type: ignore[assignment]  # the import raises ImportError
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        del sys.modules[_PROBED]


_import_arraymath_without_probe()

from numba import njit  # noqa: E402
