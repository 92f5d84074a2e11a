"""Contacts between rigid bodies: all-pairs vertex-edge detection and the N matrix.

Detection (spec, "Rigid bodies"): for every pair a < b, every vertex of a
against every edge of b, then every vertex of b against every edge of a. The
closest point c of the edge to the vertex p is at t = (p - x0)·e / e·e clamped
to [0, 1]; d = p - c; a contact when |d| < r_a + r_b (strict), normal d / |d|
from the edge's body to the vertex's. A contact is stored with the lower body
index first (i0 < i1) and its normal pointing from i0 to i1; r0, r1 are the
contact points (the vertex for the vertex's body, c for the edge's) minus
each body's centre of mass.

The contacts form a set ordered by (i0, i1, r0.x, r0.y, r1.x, r1.y, n.x,
n.y) with components equal within 1e-9, and a contact equal to one already in
the set is dropped: a vertex meeting a vertex is found against both edges of
each and kept once.

Column k of N (3N, K): rows of body i0 get (-n, -(r0 × n)), rows of i1 get
(n, r1 × n), so (Nᵀ q̇)_k = n·(v1 - v0) at the contact: > 0 separating.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.rigid.kernels import world_points

__all__ = ["Contacts", "detect_contacts", "contact_matrix", "EQUAL_WITHIN", "no_contacts"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

EQUAL_WITHIN = 1e-9
"""Components of two contacts closer than this are equal (the set's ordering)."""


@dataclass(frozen=True)
class Contacts:
    """K contacts, in the set's order. ``pairs`` (K, 2) body indices i0 < i1; ``normals``
    (K, 2) unit, from i0 to i1; ``r0``, ``r1`` (K, 2) contact points relative to each
    body's centre of mass (m); ``positions`` (K, 2) world points on the edge (m);
    ``distances`` (K,) vertex-edge distances (m, less than the sum of the radii)."""

    pairs: IntArray
    normals: FloatArray
    r0: FloatArray
    r1: FloatArray
    positions: FloatArray
    distances: FloatArray

    def __len__(self) -> int:
        return int(self.pairs.shape[0])

    def subset(self, keep: NDArray[np.bool_] | IntArray) -> Contacts:
        return Contacts(self.pairs[keep], self.normals[keep], self.r0[keep], self.r1[keep],
                        self.positions[keep], self.distances[keep])


def no_contacts() -> Contacts:
    z = np.zeros((0, 2))
    return Contacts(np.zeros((0, 2), dtype=np.int64), z, z.copy(), z.copy(), z.copy(), np.zeros(0))


def _less(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    """The set's ordering: indices exactly, then each float unless equal within 1e-9."""
    if a[0] != b[0]:
        return a[0] < b[0]
    if a[1] != b[1]:
        return a[1] < b[1]
    for x, y in zip(a[2:], b[2:]):
        if abs(x - y) > EQUAL_WITHIN:
            return x < y
    return False


def _insert(ordered: list[tuple[float, ...]], key: tuple[float, ...]) -> bool:
    """Insert ``key`` where the ordering puts it; False (and nothing done) for a duplicate."""
    lo, hi = 0, len(ordered)
    while lo < hi:  # the first element not less than key
        mid = (lo + hi) // 2
        if _less(ordered[mid], key):
            lo = mid + 1
        else:
            hi = mid
    if lo < len(ordered) and not _less(key, ordered[lo]):
        return False
    ordered.insert(lo, key)
    return True


def detect_contacts(X: FloatArray, theta: FloatArray, body_vertices: FloatArray,
                    offsets: IntArray, owner: IntArray, following: IntArray,
                    r: FloatArray, cull: bool = True) -> Contacts:
    """Every contact between the bodies at (X, theta), in the set's order.

    ``body_vertices`` (Vt, 2), ``offsets`` (N + 1,), ``owner`` / ``following`` (Vt,) as in
    :class:`fosssim.kinds.rigid.model.RigidModel`; ``r`` (N,) radii. ``cull=False``
    searches even the pairs too far apart to touch (the same contacts, slower).
    """
    n = int(X.shape[0])
    if n < 2:
        return no_contacts()
    world = world_points(X, theta, owner, body_vertices)
    # Each body lies within its extent (the farthest vertex from its centre of mass): a pair
    # farther apart than both extents and radii cannot touch, and is not searched. The
    # contacts found, and their order, are those of searching every pair.
    far = np.sqrt(body_vertices[:, 0] ** 2 + body_vertices[:, 1] ** 2)
    extent = np.maximum.reduceat(far, offsets[:-1]) if far.size else np.zeros(n)
    ordered: list[tuple[float, ...]] = []
    extra: dict[tuple[float, ...], tuple[float, float, float]] = {}
    for a in range(n):
        for b in range(a + 1, n):
            reach = r[a] + r[b]
            gap = X[b] - X[a]
            if cull and gap[0] * gap[0] + gap[1] * gap[1] > (
                    (extent[a] + extent[b] + reach) ** 2 * (1 + 1e-12)):
                continue
            for vb, eb in ((a, b), (b, a)):
                _vertex_edge(world, offsets, following, X, vb, eb, reach, ordered, extra)
    if not ordered:
        return no_contacts()
    keys = np.array(ordered)
    more = np.array([extra[k] for k in ordered])
    return Contacts(pairs=keys[:, 0:2].astype(np.int64), r0=keys[:, 2:4], r1=keys[:, 4:6],
                    normals=keys[:, 6:8], positions=more[:, 0:2], distances=more[:, 2])


def _vertex_edge(world: FloatArray, offsets: IntArray, following: IntArray, X: FloatArray,
                 vb: int, eb: int, reach: float, ordered: list[tuple[float, ...]],
                 extra: dict[tuple[float, ...], tuple[float, float, float]]) -> None:
    """The contacts of body vb's vertices with body eb's edges, added in (vertex, edge) order."""
    p = world[offsets[vb]:offsets[vb + 1]]                       # (nv, 2)
    rows = np.arange(offsets[eb], offsets[eb + 1])
    x0, x1 = world[rows], world[following[rows]]                 # (ne, 2)
    e = x1 - x0
    ee = e[:, 0] * e[:, 0] + e[:, 1] * e[:, 1]
    rel = p[:, None, :] - x0[None, :, :]                         # (nv, ne, 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (rel[..., 0] * e[None, :, 0] + rel[..., 1] * e[None, :, 1]) / ee[None, :]
    t = np.where(ee[None, :] > 0, np.clip(t, 0.0, 1.0), 0.0)
    c = x0[None, :, :] + t[..., None] * e[None, :, :]
    d = p[:, None, :] - c
    dist = np.sqrt(d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1])
    hits = np.argwhere((dist < reach) & (dist > 0))  # row-major: vertex, then edge
    for vi, ei in hits:
        nrm = d[vi, ei] / dist[vi, ei]                # from the edge's body to the vertex's
        rv = p[vi] - X[vb]
        rc = c[vi, ei] - X[eb]
        if vb < eb:
            key = (vb, eb, rv[0], rv[1], rc[0], rc[1], -nrm[0], -nrm[1])
        else:
            key = (eb, vb, rc[0], rc[1], rv[0], rv[1], nrm[0], nrm[1])
        key = tuple(float(k) for k in key)
        if _insert(ordered, key):
            extra[key] = (float(c[vi, ei, 0]), float(c[vi, ei, 1]), float(dist[vi, ei]))


def contact_matrix(contacts: Contacts, n: int) -> FloatArray:
    """N (3n, K): column k maps the generalized velocity to contact k's normal speed."""
    k = len(contacts)
    N = np.zeros((3 * n, k))
    if k == 0:
        return N
    cols = np.arange(k)
    i0, i1 = contacts.pairs[:, 0], contacts.pairs[:, 1]
    nx, ny = contacts.normals[:, 0], contacts.normals[:, 1]
    r0, r1 = contacts.r0, contacts.r1
    N[3 * i0, cols] = -nx
    N[3 * i0 + 1, cols] = -ny
    N[3 * i0 + 2, cols] = -(r0[:, 0] * ny - r0[:, 1] * nx)
    N[3 * i1, cols] = nx
    N[3 * i1 + 1, cols] = ny
    N[3 * i1 + 2, cols] = r1[:, 0] * ny - r1[:, 1] * nx
    return N
