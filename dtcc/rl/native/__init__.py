"""The native evaluation backend: classic-control episodes as numba kernels.

Importing this package does not import numba; ``dtcc.rl.native.evaluator`` does.
"""

from dtcc.rl.native.tasks import ENV_CODES, native_code

__all__ = ["ENV_CODES", "native_code"]
