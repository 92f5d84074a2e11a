"""Semi-Lagrangian advection on the MAC grid, as the original interpolates (spec, "Advection").

Every function is elementwise numpy over whole fields: each output value is
computed with the same operations in the same order as the original's loops,
so the results are its bits. Positions (y, x) are in grid units: row y
downwards, column x rightwards; u[i, j] sits at (i, j + 0.5), v[i, j] at
(i + 0.5, j), cell (i, j) at (i, j).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

__all__ = ["sample_u", "sample_v", "sample_cells", "advect_u", "advect_v", "advect_cells"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


def _int(x: FloatArray, lo: int, hi: int) -> IntArray:
    """clamp(int(x), lo, hi), int truncating towards zero as C++ does."""
    with np.errstate(invalid="ignore"):
        return np.clip(np.trunc(np.nan_to_num(x, nan=0.0, posinf=hi, neginf=lo)), lo, hi).astype(np.intp)


def _lerp(a: FloatArray, b: FloatArray, w: FloatArray) -> FloatArray:
    return (1.0 - w) * a + w * b


def _bilinear(f: FloatArray, i1: IntArray, j1: IntArray, s: FloatArray, t: FloatArray) -> FloatArray:
    return _lerp(_lerp(f[i1, j1], f[i1 + 1, j1], s), _lerp(f[i1, j1 + 1], f[i1 + 1, j1 + 1], s), t)


def sample_u(u: FloatArray, y: FloatArray, x: FloatArray) -> FloatArray:
    """u interpolated at (y, x); u is (N+2, N+1)."""
    n = u.shape[1] - 1
    i1 = _int(y, 0, n)
    j1 = _int(x - 0.5, 0, n - 1)
    s = np.clip(y - i1, 0.0, 1.0)
    t = np.clip(x - j1 - 0.5, 0.0, 1.0)
    return _bilinear(u, i1, j1, s, t)


def sample_v(v: FloatArray, y: FloatArray, x: FloatArray) -> FloatArray:
    """v interpolated at (y, x); v is (N+1, N+2)."""
    n = v.shape[0] - 1
    i1 = _int(y - 0.5, 0, n - 1)
    s = np.clip(y - i1 - 0.5, 0.0, 1.0)
    j1 = _int(x, 0, n)
    t = np.clip(x - j1, 0.0, 1.0)
    return _bilinear(v, i1, j1, s, t)


def sample_cells(d: FloatArray, y: FloatArray, x: FloatArray) -> FloatArray:
    """A cell field ((N+2, N+2), the dye) interpolated at (y, x), clamped to the fluid's box."""
    n = d.shape[0] - 2
    y = np.clip(y, 0.5, n + 0.5)
    x = np.clip(x, 0.5, n + 0.5)
    i1 = _int(y, 0, n)
    j1 = _int(x, 0, n)
    return _bilinear(d, i1, j1, y - i1, x - j1)


@lru_cache(maxsize=16)
def _points(rows: tuple[int, int], cols: tuple[int, int], dy: float,
            dx: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Integer (i, j) of the domain's points and their positions (i + dy, j + dx), all (R, C)."""
    i = np.arange(rows[0], rows[1] + 1, dtype=np.float64)[:, None]
    j = np.arange(cols[0], cols[1] + 1, dtype=np.float64)[None, :]
    ii, jj = np.broadcast_arrays(i, j)
    return ii, jj, ii + dy, jj + dx


def advect_u(u: FloatArray, v: FloatArray, dt0: float) -> FloatArray:
    """u carried back along (u, v) over dt0 = dt·N cells per unit velocity: i in 1..N, j in 0..N."""
    n = u.shape[1] - 1
    ii, jj, y, x = _points((1, n), (0, n), 0.0, 0.5)
    bi = ii - dt0 * sample_v(v, y, x)
    bj = x - dt0 * sample_u(u, y, x)
    out = u.copy()  # ghosts pass through
    out[1:n + 1, 0:n + 1] = sample_u(u, bi, bj)
    return out


def advect_v(u: FloatArray, v: FloatArray, dt0: float) -> FloatArray:
    """v carried back along (u, v): i in 0..N, j in 1..N."""
    n = v.shape[0] - 1
    ii, jj, y, x = _points((0, n), (1, n), 0.5, 0.0)
    bi = y - dt0 * sample_v(v, y, x)
    bj = jj - dt0 * sample_u(u, y, x)
    out = v.copy()
    out[0:n + 1, 1:n + 1] = sample_v(v, bi, bj)
    return out


def advect_cells(d: FloatArray, u: FloatArray, v: FloatArray, dt0: float) -> FloatArray:
    """A cell field (the dye) carried back along (u, v) over the fluid cells 1..N."""
    n = d.shape[0] - 2
    ii, jj, y, x = _points((1, n), (1, n), 0.0, 0.0)
    bi = y - dt0 * sample_v(v, y, x)
    bj = x - dt0 * sample_u(u, y, x)
    out = d.copy()
    out[1:n + 1, 1:n + 1] = sample_cells(d, bi, bj)
    return out
