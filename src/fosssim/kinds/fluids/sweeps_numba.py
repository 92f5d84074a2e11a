"""The Gauss-Seidel sweeps (and the advection) as the original writes them, compiled with numba.

The twin of ``sweeps_numpy`` (same functions, same arguments, same bits): loops
updating in place, in the pipelined anti-diagonal order of ``sweeps_numpy``, which
gives every cell the value of the i-ascending, j-ascending sweeps. numba compiles
without fast-math, so no operation is reordered or fused (no FMA), and each
value is computed with the operations of the spec in their order. Importing this
module raises ImportError where numba is not installed (``step.kernels`` then
falls back on numpy).
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["diffuse_u", "diffuse_v", "pressure", "diffuse_cells", "advect_u", "advect_v",
           "advect_cells"]

FloatArray = NDArray[np.float64]

_jit = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")


@_jit
def _diffuse(x0: FloatArray, a: float, iterations: int, r0: int, r1: int, c0: int,
             c1: int) -> FloatArray:
    x = x0.copy()
    nrows, ncols = x.shape
    diagonals = (r1 - r0) + (c1 - c0) + 1
    rounds = diagonals + 2 * (iterations - 1) if iterations > 0 else 0
    # The sweeps' pipelined anti-diagonals (see sweeps_numpy): the cells of a round are
    # independent, so their divisions overlap in the processor instead of waiting on the
    # left neighbour; each cell's value is the one the i-then-j loops give.
    for r in range(rounds):
        for sweep in range(max(0, (r - diagonals + 2) // 2), min(iterations - 1, r // 2) + 1):
            k = r - 2 * sweep
            for i in range(max(r0, r0 + k - (c1 - c0)), min(r1, r0 + k) + 1):
                j = c0 + k - (i - r0)
                # neighbours inside the array, summed left, right, down, up
                n = 0
                s = 0.0
                if j > 0:
                    s = x[i, j - 1]
                    n += 1
                if j < ncols - 1:
                    s = x[i, j + 1] if n == 0 else s + x[i, j + 1]
                    n += 1
                if i < nrows - 1:
                    s = x[i + 1, j] if n == 0 else s + x[i + 1, j]
                    n += 1
                if i > 0:
                    s = x[i - 1, j] if n == 0 else s + x[i - 1, j]
                    n += 1
                x[i, j] = (x0[i, j] + a * s) / (1.0 + n * a)
    return x


def diffuse_u(x0: FloatArray, a: float, iterations: int) -> FloatArray:
    """Implicit diffusion of u ((N+2, N+1)) over i in 1..N, j in 0..N (see sweeps_numpy)."""
    n = x0.shape[0] - 2
    return _diffuse(np.ascontiguousarray(x0, dtype=np.float64), float(a), int(iterations),
                    1, n, 0, n)


def diffuse_v(x0: FloatArray, a: float, iterations: int) -> FloatArray:
    """Implicit diffusion of v ((N+1, N+2)) over i in 0..N, j in 1..N."""
    n = x0.shape[0] - 1
    return _diffuse(np.ascontiguousarray(x0, dtype=np.float64), float(a), int(iterations),
                    0, n, 1, n)


def diffuse_cells(x0: FloatArray, a: float, iterations: int) -> FloatArray:
    """Implicit diffusion of a cell field ((N+2, N+2)) over the fluid cells 1..N."""
    n = x0.shape[0] - 2
    return _diffuse(np.ascontiguousarray(x0, dtype=np.float64), float(a), int(iterations),
                    1, n, 1, n)


@_jit
def _pressure(div: FloatArray, iterations: int) -> FloatArray:
    n = div.shape[0] - 2
    p = np.zeros_like(div)
    diagonals = 2 * n - 1
    rounds = diagonals + 2 * (iterations - 1) if iterations > 0 else 0
    for r in range(rounds):  # pipelined anti-diagonals, as in _diffuse
        for sweep in range(max(0, (r - diagonals + 2) // 2), min(iterations - 1, r // 2) + 1):
            k = r - 2 * sweep
            for i in range(max(1, 1 + k - (n - 1)), min(n, 1 + k) + 1):
                j = 1 + k - (i - 1)
                s = div[i, j]
                c = 0
                if i > 1:
                    s += p[i - 1, j]
                    c += 1
                if i < n:
                    s += p[i + 1, j]
                    c += 1
                if j > 1:
                    s += p[i, j - 1]
                    c += 1
                if j < n:
                    s += p[i, j + 1]
                    c += 1
                p[i, j] = s / c
    return p


def pressure(div: FloatArray, iterations: int) -> FloatArray:
    """The pressure Poisson solve ((N+2, N+2)) from p = 0 (see sweeps_numpy)."""
    return _pressure(np.ascontiguousarray(div, dtype=np.float64), int(iterations))


# --- advection: the elementwise numpy of ``advection``, as loops (same operations) ---------


@_jit
def _clamp01(w: float) -> float:
    return 0.0 if w < 0.0 else (1.0 if w > 1.0 else w)  # NaN passes, as in np.clip


@_jit
def _int(x: float, lo: int, hi: int) -> int:
    if x != x:
        x = 0.0  # as numpy's nan_to_num, then the clamp
    if x > hi:
        return hi
    if x < lo:
        return lo
    return int(x)


@_jit
def _bilinear(f: FloatArray, i1: int, j1: int, s: float, t: float) -> float:
    a = (1.0 - s) * f[i1, j1] + s * f[i1 + 1, j1]
    b = (1.0 - s) * f[i1, j1 + 1] + s * f[i1 + 1, j1 + 1]
    return (1.0 - t) * a + t * b


@_jit
def _sample_u(u: FloatArray, y: float, x: float) -> float:
    n = u.shape[1] - 1
    i1 = _int(y, 0, n)
    j1 = _int(x - 0.5, 0, n - 1)
    return _bilinear(u, i1, j1, _clamp01(y - i1), _clamp01(x - j1 - 0.5))


@_jit
def _sample_v(v: FloatArray, y: float, x: float) -> float:
    n = v.shape[0] - 1
    i1 = _int(y - 0.5, 0, n - 1)
    s = _clamp01(y - i1 - 0.5)
    j1 = _int(x, 0, n)
    return _bilinear(v, i1, j1, s, _clamp01(x - j1))


@_jit
def _sample_cells(d: FloatArray, y: float, x: float) -> float:
    n = d.shape[0] - 2
    y = 0.5 if y < 0.5 else (n + 0.5 if y > n + 0.5 else y)
    x = 0.5 if x < 0.5 else (n + 0.5 if x > n + 0.5 else x)
    i1 = _int(y, 0, n)
    j1 = _int(x, 0, n)
    return _bilinear(d, i1, j1, y - i1, x - j1)


@_jit
def _advect_u(u: FloatArray, v: FloatArray, dt0: float) -> FloatArray:
    n = u.shape[1] - 1
    out = u.copy()
    for i in range(1, n + 1):
        for j in range(0, n + 1):
            y, x = float(i), j + 0.5
            bi = y - dt0 * _sample_v(v, y, x)
            bj = x - dt0 * _sample_u(u, y, x)
            out[i, j] = _sample_u(u, bi, bj)
    return out


@_jit
def _advect_v(u: FloatArray, v: FloatArray, dt0: float) -> FloatArray:
    n = v.shape[0] - 1
    out = v.copy()
    for i in range(0, n + 1):
        for j in range(1, n + 1):
            y, x = i + 0.5, float(j)
            bi = y - dt0 * _sample_v(v, y, x)
            bj = x - dt0 * _sample_u(u, y, x)
            out[i, j] = _sample_v(v, bi, bj)
    return out


@_jit
def _advect_cells(d: FloatArray, u: FloatArray, v: FloatArray, dt0: float) -> FloatArray:
    n = d.shape[0] - 2
    out = d.copy()
    for i in range(1, n + 1):
        for j in range(1, n + 1):
            y, x = float(i), float(j)
            bi = y - dt0 * _sample_v(v, y, x)
            bj = x - dt0 * _sample_u(u, y, x)
            out[i, j] = _sample_cells(d, bi, bj)
    return out


def _f64(a: FloatArray) -> FloatArray:
    return np.ascontiguousarray(a, dtype=np.float64)


def advect_u(u: FloatArray, v: FloatArray, dt0: float) -> FloatArray:
    """u carried back along (u, v) (see ``advection.advect_u``)."""
    return _advect_u(_f64(u), _f64(v), float(dt0))


def advect_v(u: FloatArray, v: FloatArray, dt0: float) -> FloatArray:
    """v carried back along (u, v) (see ``advection.advect_v``)."""
    return _advect_v(_f64(u), _f64(v), float(dt0))


def advect_cells(d: FloatArray, u: FloatArray, v: FloatArray, dt0: float) -> FloatArray:
    """A cell field carried back along (u, v) (see ``advection.advect_cells``)."""
    return _advect_cells(_f64(d), _f64(u), _f64(v), float(dt0))
