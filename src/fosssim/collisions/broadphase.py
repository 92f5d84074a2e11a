"""Broad phase: which particle-particle and particle-edge pairs may touch.

A detector takes axis-aligned boxes (``lo``, ``hi`` of shape (K, 2)) of the
particles and of the edges and returns every pair whose boxes overlap (closed
test), as :class:`Candidates`: particle pairs ``(i, j)`` with i < j and
particle-edge pairs ``(i, e)`` with i not an end of e, each sorted in the
spec's visiting order. What goes into the boxes (radius, thickness, the sweep
of a step) is the caller's business; the narrow phase then tests the pairs
exactly.

- ``allpairs``: tests every pair (in blocks, vectorized), O(N^2).
- ``contest`` (:func:`grid`): a uniform grid; only pairs sharing a cell are
  tested, O(N) for evenly spread objects. It returns exactly the pairs
  ``allpairs`` returns (the property tests check this on random scenes).

Halfplanes need no broad phase: there are few of them and each is tested
against all particles at once.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Candidates", "allpairs", "grid", "grid_numpy", "detector", "DETECTORS"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_BLOCK = 2_000_000  # box tests per vectorized block in allpairs
_MAX_CELLS = 4096  # an object covering more grid cells is tested against everything


@dataclass(frozen=True)
class Candidates:
    """Pairs whose boxes overlap: ``pp`` (K, 2) with i < j, ``pe`` (L, 2) (particle, edge)."""

    pp: IntArray
    pe: IntArray


def overlap(lo_a: FloatArray, hi_a: FloatArray, lo_b: FloatArray, hi_b: FloatArray) -> NDArray[np.bool_]:
    """Closed overlap of boxes paired row by row (or broadcast)."""
    return ((lo_a[..., 0] <= hi_b[..., 0]) & (lo_b[..., 0] <= hi_a[..., 0])
            & (lo_a[..., 1] <= hi_b[..., 1]) & (lo_b[..., 1] <= hi_a[..., 1]))


def _pairs(rows: IntArray, cols: IntArray) -> IntArray:
    return np.stack([rows, cols], axis=1).astype(np.int64).reshape(-1, 2)


def _not_an_end(pe: IntArray, edges: IntArray) -> IntArray:
    e = edges[pe[:, 1]]
    return pe[(e[:, 0] != pe[:, 0]) & (e[:, 1] != pe[:, 0])]


def _unique_sorted(pairs: IntArray, width: int) -> IntArray:
    """Distinct rows of (K, 2) pairs with second entry < width, sorted lexicographically."""
    if len(pairs) == 0:
        return pairs.reshape(0, 2)
    key = np.unique(pairs[:, 0] * np.int64(width) + pairs[:, 1])
    return _pairs(key // width, key % width)


def allpairs(p_lo: FloatArray, p_hi: FloatArray, e_lo: FloatArray, e_hi: FloatArray,
             edges: IntArray) -> Candidates:
    """Every pair with overlapping boxes, by testing all pairs (blocks of rows at a time)."""
    n, ne = len(p_lo), len(e_lo)
    pp, pe = [], []
    rows = max(1, _BLOCK // max(n, 1))
    for s in range(0, n, rows):
        i = np.arange(s, min(n, s + rows))
        hit = overlap(p_lo[i, None], p_hi[i, None], p_lo[None], p_hi[None])
        hit &= np.arange(n)[None, :] > i[:, None]
        a, b = np.nonzero(hit)
        pp.append(_pairs(i[a], b))
    rows = max(1, _BLOCK // max(ne, 1))
    for s in range(0, n if ne else 0, rows):
        i = np.arange(s, min(n, s + rows))
        a, b = np.nonzero(overlap(p_lo[i, None], p_hi[i, None], e_lo[None], e_hi[None]))
        pe.append(_pairs(i[a], b))
    PP = np.concatenate(pp) if pp else np.zeros((0, 2), np.int64)
    PE = np.concatenate(pe) if pe else np.zeros((0, 2), np.int64)
    return Candidates(PP, _not_an_end(PE, edges))


# ---------------------------------------------------------------------------
# uniform grid


def _expand(starts: IntArray, counts: IntArray) -> tuple[IntArray, IntArray]:
    """For ranges [starts[k], starts[k] + counts[k]): (owner k, position) of every member."""
    owner = np.repeat(np.arange(len(starts)), counts)
    first = np.cumsum(counts) - counts
    pos = np.arange(int(counts.sum())) - np.repeat(first, counts) + starts[owner]
    return owner, pos


class _Grid:
    """Cells of side ``h``; each object is entered in every cell its box touches."""

    def __init__(self, lo: FloatArray, hi: FloatArray, h: float):
        self.origin = lo.min(axis=0)
        self.h = h
        c0 = np.floor((lo - self.origin) / h).astype(np.int64)
        c1 = np.floor((hi - self.origin) / h).astype(np.int64)
        self.span = c1 - c0 + 1
        self.c0 = c0
        self.rows = int(c1[:, 1].max()) + 1 if len(c1) else 1

    def cells(self, objects: IntArray) -> tuple[IntArray, IntArray]:
        """(cell keys, object) of every cell entry of ``objects``, sorted by key."""
        nx, ny = self.span[objects, 0], self.span[objects, 1]
        owner, local = _expand(np.zeros(len(objects), np.int64), nx * ny)
        cx = self.c0[objects[owner], 0] + local // ny[owner]
        cy = self.c0[objects[owner], 1] + local % ny[owner]
        key = cx * self.rows + cy
        order = np.argsort(key, kind="stable")
        return key[order], objects[owner][order]


def _cell_size(lo: FloatArray, hi: FloatArray) -> float:
    ext = (hi - lo).max(axis=1)
    h = float(np.percentile(ext, 90)) if len(ext) else 1.0
    span = float((hi.max(axis=0) - lo.min(axis=0)).max()) if len(ext) else 1.0
    # At most 1e9 cells a side keeps cell keys (x * rows + y) inside int64; a coarser
    # floor would let one far-away particle put all the others into a single cell.
    return max(h, 1e-9 * span, 1e-300)


def grid(p_lo: FloatArray, p_hi: FloatArray, e_lo: FloatArray, e_hi: FloatArray,
         edges: IntArray) -> Candidates:
    """Every pair with overlapping boxes, found through a uniform grid.

    With the compiled kernels (``fosssim.kernels.compiled_collisions``) and finite boxes,
    their grid gives the same pairs (the set is fixed by the box test) in one pass.
    """
    from fosssim.kernels import compiled_collisions

    kern = compiled_collisions()
    if kern is not None and len(p_lo) and bool(np.isfinite(p_lo).all() & np.isfinite(p_hi).all()
                                              & np.isfinite(e_lo).all() & np.isfinite(e_hi).all()):
        pp, pe = kern.grid_pairs(np.ascontiguousarray(p_lo, np.float64),
                                 np.ascontiguousarray(p_hi, np.float64),
                                 np.ascontiguousarray(e_lo, np.float64).reshape(-1, 2),
                                 np.ascontiguousarray(e_hi, np.float64).reshape(-1, 2),
                                 np.ascontiguousarray(edges, np.int64).reshape(-1, 2))
        return Candidates(pp, pe)
    return grid_numpy(p_lo, p_hi, e_lo, e_hi, edges)


def grid_numpy(p_lo: FloatArray, p_hi: FloatArray, e_lo: FloatArray, e_hi: FloatArray,
               edges: IntArray) -> Candidates:
    """:func:`grid` on the plain numpy path (cells as sorted keys)."""
    n, ne = len(p_lo), len(e_lo)
    if n == 0:
        return Candidates(np.zeros((0, 2), np.int64), np.zeros((0, 2), np.int64))
    lo = np.concatenate([p_lo, e_lo])
    hi = np.concatenate([p_hi, e_hi])
    g = _Grid(lo, hi, _cell_size(lo, hi))
    big = g.span.prod(axis=1) > _MAX_CELLS
    objs = np.arange(n + ne)
    pkey, pobj = g.cells(objs[:n][~big[:n]])
    pp_parts, pe_parts = [], []

    # particles sharing a cell: each entry with the later entries of its run
    run_end = np.searchsorted(pkey, pkey, side="right")
    a, b = _expand(np.arange(len(pkey)) + 1, run_end - np.arange(len(pkey)) - 1)
    i, j = pobj[a], pobj[b]
    pp_parts.append(_pairs(np.minimum(i, j), np.maximum(i, j)))

    # edges with the particles in their cells
    if ne:
        ekey, eobj = g.cells(objs[n:][~big[n:]])
        start = np.searchsorted(pkey, ekey, side="left")
        end = np.searchsorted(pkey, ekey, side="right")
        a, b = _expand(start, end - start)
        pe_parts.append(_pairs(pobj[b], eobj[a] - n))

    # objects too big for the grid: against every particle (and big particles against edges)
    for k in np.flatnonzero(big):
        hit = np.flatnonzero(overlap(lo[k], hi[k], p_lo, p_hi))
        if k < n:
            hit = hit[hit != k]
            pp_parts.append(_pairs(np.minimum(hit, k), np.maximum(hit, k)))
            eh = np.flatnonzero(overlap(lo[k], hi[k], e_lo, e_hi))
            pe_parts.append(_pairs(np.full(len(eh), k), eh))
        else:
            pe_parts.append(_pairs(hit, np.full(len(hit), k - n)))

    PP = np.concatenate(pp_parts)
    PP = PP[overlap(p_lo[PP[:, 0]], p_hi[PP[:, 0]], p_lo[PP[:, 1]], p_hi[PP[:, 1]])]
    PP = _unique_sorted(PP, n)
    if pe_parts:
        PE = np.concatenate(pe_parts)
        PE = PE[overlap(p_lo[PE[:, 0]], p_hi[PE[:, 0]], e_lo[PE[:, 1]], e_hi[PE[:, 1]])]
        PE = _not_an_end(_unique_sorted(PE, ne), edges)
    else:
        PE = np.zeros((0, 2), np.int64)
    return Candidates(PP, PE)


Detector = Callable[[FloatArray, FloatArray, FloatArray, FloatArray, IntArray], Candidates]
DETECTORS: dict[str, Detector] = {"allpairs": allpairs, "contest": grid}


def detector(name: str) -> Detector:
    """The broad phase named by a scene's ``<collisiondetection type=...>``."""
    return DETECTORS[name]
