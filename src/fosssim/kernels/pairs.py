"""Per-pair gradients of springs, gravitation and vortices, in numpy (the plain path).

Shapes: ``x``, ``v`` are (2N,) float64 (particle p at [2p, 2p+1]); ``i``, ``j`` are (K,)
int64 particle indices; per-pair parameters are (K,). Each function returns ``g`` of
shape (K, 2): +dU/dx on particle j (and -g on particle i). Units are the scene's.

``pairs_numba`` computes the same values with the same operations in the same order,
so the two give the same bits.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["differences", "spring_gradients", "gravity_gradients", "vortex_gradients"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def differences(x: FloatArray, i: IntArray, j: IntArray) -> tuple[FloatArray, FloatArray]:
    """``d = x_j - x_i`` (K, 2) and ``l2 = |d|^2`` (K,)."""
    X = x.reshape(-1, 2)
    d = np.take(X, j, axis=0)  # np.take gathers rows several times faster than X[j]
    d -= np.take(X, i, axis=0)
    return d, d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]


def spring_gradients(x: FloatArray, v: FloatArray, i: IntArray, j: IntArray, k: FloatArray,
                     l0: FloatArray, b: FloatArray, damped: bool) -> FloatArray:
    """Springs U = k/2 (l - l0)^2 with damping b n (n . dv): ``k (l - l0) n + b (n . dv) n``.

    Written with one division a spring, as ``(k (l - l0) / l) d + (b (d . dv) / l^2) d``
    (n = d / l never formed): the divider bounds the compiled loop, and the twin in
    ``pairs_numba`` computes these same expressions in this order.
    """
    d, l2 = differences(x, i, j)
    l = np.sqrt(l2)
    g = (k * (l - l0) / l)[:, None] * d
    if damped:
        V = v.reshape(-1, 2)
        dv = V[j] - V[i]
        g += (b * (d[:, 0] * dv[:, 0] + d[:, 1] * dv[:, 1]) / l2)[:, None] * d
    return g


def gravity_gradients(x: FloatArray, i: IntArray, j: IntArray, Gmm: FloatArray) -> FloatArray:
    """Gravitation U = -G m_i m_j / l (``Gmm`` = G m_i m_j): ``(Gmm / l^2) n``, computed as
    ``(Gmm / (l^2 l)) d`` (one square root and one division a pair)."""
    d, l2 = differences(x, i, j)
    return (Gmm / (l2 * np.sqrt(l2)))[:, None] * d


def vortex_gradients(x: FloatArray, v: FloatArray, i: IntArray, j: IntArray, kbs: FloatArray,
                     kvc: FloatArray) -> FloatArray:
    """Vortices around i driving j, F_j = kvc / l^2 (kbs perp(n) - (v_j - v_i)) with
    perp(n) = (-n_y, n_x): ``-F_j`` (no energy: the "gradient" the integrators add)."""
    d, l2 = differences(x, i, j)
    l = np.sqrt(l2)
    n = d / l[:, None]
    V = v.reshape(-1, 2)
    dv = V[j] - V[i]
    s = kvc / (l * l)
    F = np.empty_like(d)
    F[:, 0] = s * (kbs * -n[:, 1] - dv[:, 0])
    F[:, 1] = s * (kbs * n[:, 0] - dv[:, 1])
    return -F
