"""``dtcc.jit``: the kernels load without scipy, and numba's BLAS functions still work."""

from __future__ import annotations

import subprocess
import sys

_PROBE = """
import sys
from dtcc.rl.native.evaluator import warm_up
warm_up()
print("after kernels:", "scipy.linalg" in sys.modules)
import numba, numpy as np
dot = numba.njit(lambda a, b: np.dot(a, b))
print("dot:", dot(np.arange(3.0), np.arange(3.0)), "scipy.linalg" in sys.modules)
"""


def test_kernels_load_without_scipy_and_dot_still_compiles() -> None:
    """A fresh interpreter: warm-up imports no scipy; a later ``np.dot`` kernel imports it."""
    done = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                          check=True, timeout=600)
    assert done.stdout.splitlines() == ["after kernels: False", "dot: 5.0 True"]
