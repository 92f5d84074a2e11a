"""Vectorized geometry of the collision tests: closest points, boxes, distances.

Positions are (N, 2) float64 arrays (``x.reshape(-1, 2)``); every function
works on K pairs at once and returns arrays of K rows. Dot products are written
out component by component so that a batch of one gives bit-for-bit the same
result as a batch of many (the sequential responses re-test single pairs).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["dot", "norm", "segment_closest", "particle_boxes", "edge_boxes", "swept_boxes",
           "halfplane_vectors", "BOX_PAD"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

# Boxes are padded by this fraction of the coordinates' size so that a pair
# whose exact distance test passes is never lost to rounding in the box test.
BOX_PAD = 1e-9


def dot(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise dot products of (K, 2) arrays -> (K,)."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def norm(a: FloatArray) -> FloatArray:
    """Row-wise Euclidean lengths of (K, 2) arrays -> (K,)."""
    return np.sqrt(dot(a, a))


def segment_closest(p: FloatArray, a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Closest points to ``p`` on segments ``a``-``b`` (all (K, 2)).

    Returns ``alpha`` (K,), the clamped parameter (0 at ``a``, 1 at ``b``), and
    the closest points ``a + alpha (b - a)`` (K, 2), as the original computes them.
    """
    ab = b - a
    with np.errstate(invalid="ignore", divide="ignore"):
        alpha = dot(p - a, ab) / dot(ab, ab)
    # fmax/fmin turn the 0/0 of a zero-length edge into 0, as the original's clamp does
    alpha = np.fmin(1.0, np.fmax(0.0, alpha))
    return alpha, a + alpha[:, None] * ab


def halfplane_vectors(p: FloatArray, points: FloatArray, normals: FloatArray,
                      unit: bool = False) -> FloatArray:
    """Shortest vectors from particles ``p`` to halfplane boundaries: ((q - p).n / n.n) n.

    ``points`` and ``normals`` are the halfplanes' (K, 2) rows, paired with ``p``;
    ``unit`` says the normals are unit vectors (then n.n is taken as exactly 1).
    """
    s = dot(points - p, normals)
    if not unit:
        s = s / dot(normals, normals)
    return s[:, None] * normals


def _pad(lo: FloatArray, hi: FloatArray) -> tuple[FloatArray, FloatArray]:
    pad = BOX_PAD * (1.0 + np.maximum(np.abs(lo), np.abs(hi)))
    return lo - pad, hi + pad


def particle_boxes(X: FloatArray, radii: FloatArray,
                   grow: float = 0.0) -> tuple[FloatArray, FloatArray]:
    """Axis-aligned boxes (lo, hi), each (N, 2), of discs of ``radii + grow`` at ``X``."""
    r = (radii + grow)[:, None]
    return _pad(X - r, X + r)


def edge_boxes(X: FloatArray, edges: IntArray, radii: FloatArray,
               grow: float = 0.0) -> tuple[FloatArray, FloatArray]:
    """Boxes (lo, hi), each (E, 2), of capsules of ``radii + grow`` along ``edges`` (E, 2)."""
    a, b = X[edges[:, 0]], X[edges[:, 1]]
    r = (radii + grow)[:, None]
    return _pad(np.minimum(a, b) - r, np.maximum(a, b) + r)


def swept_boxes(lo0: FloatArray, hi0: FloatArray, lo1: FloatArray,
                hi1: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Boxes around the motion from boxes (lo0, hi0) to (lo1, hi1) (linear motion stays inside)."""
    return np.minimum(lo0, lo1), np.maximum(hi0, hi1)
