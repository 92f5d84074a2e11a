"""Narrow phase: which pairs overlap at given positions, vectorized over candidates.

:class:`Shapes` holds what collision handling needs from a System (radii,
edges, halfplanes, masses); :func:`overlaps` runs the broad phase and the exact
distance tests and returns the overlapping pairs as :class:`Contacts`, sorted
in the spec's visiting order: particle i = 0..N-1, then its pairs (i, j > i),
then edges not containing i, then halfplanes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from fosssim.collisions import broadphase, response
from fosssim.collisions.hooks import hooks_for
from fosssim.collisions.geometry import (edge_boxes, halfplane_vectors, norm, particle_boxes,
                                         segment_closest)
from fosssim.collisions.response import response_masses
from fosssim.impulse import PE, PH, PP

if TYPE_CHECKING:
    from fosssim.system import System

__all__ = ["Shapes", "ImpulseHandler", "Contacts", "overlaps", "visiting_order"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


class Shapes:
    """The collision geometry of a System (arrays; positions are passed in)."""

    def __init__(self, system: System):
        self.n = system.n
        self.radii = system.radii
        self.edges = system.edges
        self.edge_radii = system.edge_radii
        self.hp_points = system.halfplane_points
        self.hp_normals = system.halfplane_normals
        self.fixed = system.fixed
        self.mass = system.m[0::2].copy()
        self.M = response_masses(self.mass, self.fixed)  # inf for fixed particles
        self.detect = broadphase.detector(system.scene.collisiondetection)
        # A user's per-contact pieces (collisions/hooks.py), None for the built-ins; the
        # impulse formulas the handlers call: the response module, or the user's.
        self.hooks = hooks_for(system)
        self.responses = self.hooks.responses if self.hooks is not None else response
        if self.hooks is not None and self.detect is broadphase.grid:
            # with a user's hooks the whole run keeps to the plain numpy path (same pairs)
            self.detect = broadphase.grid_numpy


class ImpulseHandler:
    """What every impulse-based handler starts from: the shapes and (1 + COR) / 2."""

    def __init__(self, system: System):
        self.shapes = Shapes(system)
        c = system.scene.collision
        assert c is not None
        self.cfactor = (1.0 + c.COR) / 2.0
        self.maxiters = c.maxiters


@dataclass
class Contacts:
    """K overlapping pairs in visiting order.

    ``kind`` PP/PE/PH, ``i`` the particle, ``other`` the particle/edge/halfplane,
    ``n`` (K, 2) the vector from the particle to the obstacle's closest point,
    ``dist`` its length, ``alpha`` the clamped edge parameter (0 unless PE).
    """

    kind: IntArray
    i: IntArray
    other: IntArray
    n: FloatArray
    dist: FloatArray
    alpha: FloatArray

    def __len__(self) -> int:
        return len(self.kind)


def visiting_order(kind: IntArray, i: IntArray, other: IntArray) -> IntArray:
    """Permutation sorting pairs by (particle, kind, other index): the spec's order."""
    return np.lexsort((other, kind, i))


def candidates(shapes: Shapes, lo: FloatArray, hi: FloatArray, e_lo: FloatArray,
               e_hi: FloatArray) -> broadphase.Candidates:
    return shapes.detect(lo, hi, e_lo, e_hi, shapes.edges)


def overlaps(shapes: Shapes, X: FloatArray, grow: float = 0.0,
             unit_halfplane_normals: bool = False) -> Contacts:
    """Pairs closer than the sum of their radii plus ``grow``, at positions ``X`` (N, 2).

    The halfplane vector is ((p - x).n / n.n) n, or with ``unit_halfplane_normals``
    ((p - x).n^) n^ with n^ = n / |n| (the same up to rounding; each handler uses
    the original's form).
    """
    plo, phi = particle_boxes(X, shapes.radii, 0.5 * grow)
    elo, ehi = edge_boxes(X, shapes.edges, shapes.edge_radii, 0.5 * grow)
    c = candidates(shapes, plo, phi, elo, ehi)
    r = shapes.radii

    i, j = c.pp[:, 0], c.pp[:, 1]
    n_pp = X[j] - X[i]
    d_pp = norm(n_pp)
    keep_pp = d_pp < r[i] + r[j] + grow

    pi, pe = c.pe[:, 0], c.pe[:, 1]
    a = shapes.edges[pe]
    alpha, closest = segment_closest(X[pi], X[a[:, 0]], X[a[:, 1]])
    n_pe = closest - X[pi]
    d_pe = norm(n_pe)
    keep_pe = d_pe < r[pi] + shapes.edge_radii[pe] + grow

    nh = len(shapes.hp_points)
    hi_ = np.repeat(np.arange(shapes.n), nh)
    hh = np.tile(np.arange(nh), shapes.n)
    normals = shapes.hp_normals
    if unit_halfplane_normals:
        normals = normals / norm(normals)[:, None]
    n_ph = halfplane_vectors(X[hi_], shapes.hp_points[hh], normals[hh],
                             unit=unit_halfplane_normals)
    d_ph = norm(n_ph)
    keep_ph = d_ph < r[hi_] + grow

    kind = np.concatenate([np.full(keep_pp.sum(), PP), np.full(keep_pe.sum(), PE),
                           np.full(keep_ph.sum(), PH)]).astype(np.int64)
    first = np.concatenate([i[keep_pp], pi[keep_pe], hi_[keep_ph]])
    other = np.concatenate([j[keep_pp], pe[keep_pe], hh[keep_ph]])
    order = visiting_order(kind, first, other)
    return Contacts(
        kind=kind[order], i=first[order], other=other[order],
        n=np.concatenate([n_pp[keep_pp], n_pe[keep_pe], n_ph[keep_ph]]).reshape(-1, 2)[order],
        dist=np.concatenate([d_pp[keep_pp], d_pe[keep_pe], d_ph[keep_ph]])[order],
        alpha=np.concatenate([np.zeros(keep_pp.sum()), alpha[keep_pe],
                              np.zeros(keep_ph.sum())])[order])
