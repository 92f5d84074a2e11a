"""The Theme 2 impulse formulas (spec, "Simple collisions"), vectorized over K contacts.

Each function returns velocity changes for the bodies of K contacts; a fixed
particle counts as infinite mass and its change is zero (the formulas would
give NaN with both ends of an edge fixed: ∞/∞). ``u`` are the velocities the
impulse is computed from (the state's velocities for simple collisions, the
step's displacement / dt for continuous-time ones), ``nhat`` unit normals
pointing from the particle to the obstacle, ``cfactor = (1 + COR) / 2``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fosssim.collisions.geometry import dot

__all__ = ["response_masses", "particle_particle", "particle_edge", "particle_halfplane"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def response_masses(m: FloatArray, fixed: BoolArray) -> FloatArray:
    """Per-particle masses (N,) with fixed particles at +inf, as the response sees them."""
    return np.where(fixed, np.inf, m)


def particle_particle(M1: FloatArray, M2: FloatArray, u1: FloatArray, u2: FloatArray,
                      nhat: FloatArray, cfactor: float) -> tuple[FloatArray, FloatArray]:
    """Velocity changes (K, 2) of particles 1 and 2 (masses M, inf when fixed)."""
    num = 2.0 * cfactor * dot(u2 - u1, nhat)
    with np.errstate(invalid="ignore"):
        d1 = np.where(np.isinf(M1), 0.0, num / (1.0 + M1 / M2))
        d2 = np.where(np.isinf(M2), 0.0, num / (M2 / M1 + 1.0))
    return d1[:, None] * nhat, -d2[:, None] * nhat


def particle_edge(M1: FloatArray, M2: FloatArray, M3: FloatArray, u1: FloatArray,
                  u2: FloatArray, u3: FloatArray, alpha: FloatArray, nhat: FloatArray,
                  cfactor: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Velocity changes (K, 2) of the particle (1) and the edge's ends (2, 3).

    ``alpha`` is the clamped closest-point parameter on the edge (0 at end 2).
    """
    ue = u2 + alpha[:, None] * (u3 - u2)
    num = 2.0 * cfactor * dot(ue - u1, nhat)
    b = 1.0 - alpha
    with np.errstate(invalid="ignore"):
        d1 = np.where(np.isinf(M1), 0.0, num / (1.0 + b * b * M1 / M2 + alpha * alpha * M1 / M3))
        d2 = np.where(np.isinf(M2), 0.0,
                      b * num / (M2 / M1 + b * b + alpha * alpha * M2 / M3))
        d3 = np.where(np.isinf(M3), 0.0,
                      alpha * num / (M3 / M1 + b * b * M3 / M2 + alpha * alpha))
    return d1[:, None] * nhat, -d2[:, None] * nhat, -d3[:, None] * nhat


def particle_halfplane(M1: FloatArray, u1: FloatArray, nhat: FloatArray,
                       cfactor: float) -> FloatArray:
    """Velocity change (K, 2) of a particle against an immovable halfplane."""
    d = np.where(np.isinf(M1), 0.0, 2.0 * cfactor * dot(u1, nhat))
    return -d[:, None] * nhat
