"""Pure functions over flat arrays: rigid motions and the geometry they move.

Conventions (spec, "Rigid bodies"): N bodies, X (N, 2) centres of mass (m),
theta (N,) angles (rad), V (N, 2) (m/s), omega (N,) (rad/s). A body's
vertices are stored in body space, all bodies one after another in a (Vt, 2)
array; ``offsets`` (N + 1,) delimits body b's rows ``offsets[b]:offsets[b+1]``
and ``owner`` (Vt,) names the body of every row. World point =
R(theta) b + X with R = [[c, -s], [s, c]]; the 2-D cross product is
a × b = a.x b.y - a.y b.x.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["rotate", "world_points", "next_vertex", "cross", "perp"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def rotate(theta: FloatArray, local: FloatArray) -> FloatArray:
    """R(theta_k) local_k for each row: theta (K,), local (K, 2) -> (K, 2)."""
    c, s = np.cos(theta), np.sin(theta)
    out = np.empty_like(local)
    out[:, 0] = c * local[:, 0] - s * local[:, 1]
    out[:, 1] = s * local[:, 0] + c * local[:, 1]
    return out


def world_points(X: FloatArray, theta: FloatArray, owner: IntArray,
                 local: FloatArray) -> FloatArray:
    """World positions (K, 2) of body-space points ``local`` (K, 2) of bodies ``owner`` (K,)."""
    return rotate(theta[owner], local) + X[owner]


def next_vertex(offsets: IntArray) -> IntArray:
    """For every vertex row, the row of the next vertex of its body (edge i runs i -> i+1 mod n)."""
    out = np.arange(int(offsets[-1]), dtype=np.int64) + 1
    ends = offsets[1:] - 1
    out[ends] = offsets[:-1]
    return out


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """a × b = a.x b.y - a.y b.x, row by row ((K, 2), (K, 2) -> (K,))."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def perp(a: FloatArray) -> FloatArray:
    """(-a.y, a.x): a turned a quarter counter-clockwise (the velocity of a unit spin at a)."""
    return np.stack([-a[..., 1], a[..., 0]], axis=-1)
