"""The STREAM triad ``a = b + s c``: this machine's memory bandwidth, for the benchmarks'
bandwidth bound (the bytes a step must move divided by it)."""

from __future__ import annotations

import time

import numba
import numpy as np
from numba import prange
from numpy.typing import NDArray

__all__ = ["triad_bandwidth"]

FloatArray = NDArray[np.float64]


@numba.njit(cache=True, nogil=True, parallel=True)
def _triad(a: FloatArray, b: FloatArray, c: FloatArray, s: float) -> None:
    for q in prange(a.size):
        a[q] = b[q] + s * c[q]


@numba.njit(cache=True, nogil=True)
def _triad_serial(a: FloatArray, b: FloatArray, c: FloatArray, s: float) -> None:
    for q in range(a.size):
        a[q] = b[q] + s * c[q]


def triad_bandwidth(n: int = 20_000_000, repeats: int = 7, parallel: bool = True) -> float:
    """Best-of-``repeats`` triad bandwidth in bytes per second over three float64 arrays of
    n elements (STREAM's count: 24 bytes an element, the write-allocate not counted)."""
    a = np.zeros(n)
    b = np.ones(n)
    c = np.full(n, 2.0)
    fn = _triad if parallel else _triad_serial
    fn(a, b, c, 3.0)
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn(a, b, c, 3.0)
        best = min(best, time.perf_counter() - t)
    return 24.0 * n / best
