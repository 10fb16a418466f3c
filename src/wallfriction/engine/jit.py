"""The one place for numba options (a test fails on a literal ``fastmath=`` elsewhere).

``fastmath`` keeps NaN and inf semantics (no ``nnan``/``ninf``), so that NaN detection works.
Caching is on unless ``WALLFRICTION_NUMBA_CACHE=0``; point ``NUMBA_CACHE_DIR`` at a
project-local folder when several processes may compile at once.
"""

import os

from numba import njit

FASTMATH_FLAGS = {"nsz", "arcp", "contract", "afn"}
CACHE = os.environ.get("WALLFRICTION_NUMBA_CACHE", "1") != "0"


def kernel(fn):
    """Compile ``fn`` as a serial numba kernel with the project's options."""
    return njit(fastmath=FASTMATH_FLAGS, cache=CACHE, nogil=True, error_model="numpy")(fn)


def parallel_kernel(fn):
    """Compile ``fn`` with ``prange`` loops on numba's thread pool (NUMBA_NUM_THREADS)."""
    return njit(fastmath=FASTMATH_FLAGS, cache=CACHE, nogil=True, error_model="numpy",
                parallel=True)(fn)


def inline_kernel(fn):
    """A small kernel inlined into its callers at numba IR level: hot-loop helpers whose call
    (with a dozen array arguments) would otherwise cost more than their arithmetic."""
    return njit(fastmath=FASTMATH_FLAGS, cache=CACHE, nogil=True, error_model="numpy",
                inline="always")(fn)
