"""Compiled twins of collision handling (``fosssim.collisions``), with numba.

What each kernel mirrors, operation for operation (no fast-math, so nothing is reordered or
fused and the results are the numpy path's bits, except where a root finder differs):

- :func:`grid_pairs`: ``broadphase.grid`` (the ``contest`` broad phase). Its result is a set
  defined by the closed box test, so any exact method gives the same pairs; this one enters
  boxes in a dense uniform grid and reports a pair only in the cell holding the lower-left
  corner of the two boxes' intersection (each pair once, no sort of all pairs).
- :func:`swept_boxes`: ``ccd._swept_boxes`` (``geometry.particle_boxes``/``edge_boxes``).
- :func:`ccd_sequential`: ``ccd.ContinuousTimeCollisions.handle`` after its broad phase: the
  distance bounds, the heap of pairs in visiting order, each pair's polynomials and first
  contact time (``polynomial.first_time``), the Theme 2 impulse, and the re-test of every
  pair of the moved particles still ahead (those pairs found through cell grids of the
  boxes, kept up to date as particles move: the same pairs as a test of every box, without
  a pass over all of them per response). Particle-edge polynomials of degree 3 and more are
  solved as the companion matrix's eigenvalues like the numpy path, but through LAPACK's
  complex solver (numba has no real one that returns complex values), so those roots agree
  to round-off, not to the bit; closed forms (degrees 1 and 2: every particle-particle and
  particle-halfplane pair) give the same bits.
- :func:`ccd_detect_all` and :func:`ccd_respond_all`: ``hybrid.detect_all`` (after the
  broad phase) and one pass of ``hybrid._impulse_passes``.
- :func:`boxes_at`: ``geometry.particle_boxes``/``edge_boxes`` (the penalty's broad phase).
- :func:`penalty_gradient`: ``narrowphase.overlaps`` with the penalty's thickness and
  ``PenaltyForce.add_gradient`` (sums in visiting order, as ``np.add.at`` adds them).

Shapes: positions ``qs``, ``qe``, ``v``, ``X`` are (N, 2) float64 (C order); ``radii`` (N,);
``edges`` (E, 2) int64, ``edge_radii`` (E,); ``hp_points``, ``hp_normals`` (H, 2); ``fixed``
(N,) bool; ``M`` (N,) response masses (inf where fixed). Pair keys are int64
``(i * 3 + kind) * W + other`` with ``W = max(N, E, H, 1)``: their order is the spec's visiting
order (particle, then kind PP < PE < PH, then the other index).
The handlers call these only where the scene's catalogue has no collision hooks (a user's
Python function must answer each contact then). Importing this module raises ImportError
where numba is not installed.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["grid_pairs", "swept_boxes", "ccd_sequential", "ccd_detect_all", "ccd_respond_all",
           "penalty_gradient", "boxes_at", "warm", "PP", "PE", "PH"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_jit = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")

PP, PE, PH = 0, 1, 2  # as fosssim.impulse
_BOX_PAD = 1e-9  # geometry.BOX_PAD
_MAX_CELLS = 4096  # broadphase._MAX_CELLS: bigger objects are tested against everything
_MARGIN_REL, _MARGIN_ABS, _SAMPLES = 1e-7, 1e-12, 8  # ccd's distance-bound margins
_IMAG_TOL = 1e-8  # polynomial._IMAG_TOL
_INF = math.inf
_MIN_LENGTH = 1e-10  # penalty._MIN_LENGTH


# --------------------------------------------------------------------------- small helpers
@_jit
def _pmax(a: float, b: float) -> float:
    """Python's max(a, b): a unless b > a (so max(-0.0, 0.0) is -0.0, as in the numpy path)."""
    return b if b > a else a


@_jit
def _pmin(a: float, b: float) -> float:
    """Python's min(a, b): a unless b < a."""
    return b if b < a else a


@_jit
def _grow(buf: IntArray, used: int) -> IntArray:
    """``buf`` with room for at least one more row (rows are kept, doubled capacity)."""
    if used < buf.shape[0]:
        return buf
    out = np.empty((2 * buf.shape[0] + 16,) + buf.shape[1:], buf.dtype)
    out[:used] = buf[:used]
    return out


@_jit
def _grow_to(buf: IntArray, rows: int) -> IntArray:
    """``buf`` with room for at least ``rows`` rows (rows kept, capacity at least doubled)."""
    if rows <= buf.shape[0]:
        return buf
    out = np.empty((max(rows, 2 * buf.shape[0] + 16),) + buf.shape[1:], buf.dtype)
    out[:buf.shape[0]] = buf
    return out


@_jit
def _sort_small(a: IntArray, n: int) -> None:
    """Insertion sort of a[:n] in place (short lists: a particle's pairs, a polynomial's
    roots; compiled once for each array type it is given)."""
    for k in range(1, n):
        x = a[k]
        j = k - 1
        while j >= 0 and a[j] > x:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = x


@_jit
def _overlap(lo: FloatArray, hi: FloatArray, a: int, lo2: FloatArray, hi2: FloatArray,
             b: int) -> bool:
    """broadphase.overlap of box a of (lo, hi) and box b of (lo2, hi2) (closed). The
    comparisons are combined with & (no branches: their outcomes are hard to predict)."""
    return ((lo[a, 0] <= hi2[b, 0]) & (lo2[b, 0] <= hi[a, 0])
            & (lo[a, 1] <= hi2[b, 1]) & (lo2[b, 1] <= hi[a, 1]))


# --------------------------------------------------------------------------- boxes
@_jit
def _pad_into(lo: FloatArray, hi: FloatArray, k: int, lx: float, ly: float, hx: float,
              hy: float) -> None:
    """geometry._pad of one box, written to row k."""
    px = _BOX_PAD * (1.0 + max(abs(lx), abs(hx)))
    py = _BOX_PAD * (1.0 + max(abs(ly), abs(hy)))
    lo[k, 0] = lx - px
    lo[k, 1] = ly - py
    hi[k, 0] = hx + px
    hi[k, 1] = hy + py


@_jit
def _particle_swept(qs: FloatArray, qe: FloatArray, radii: FloatArray, p: int,
                    lo: FloatArray, hi: FloatArray, t0: FloatArray, t1: FloatArray) -> None:
    """Row p of the swept particle boxes (t0, t1: (1, 2) scratch for the two end boxes)."""
    r = radii[p] + 0.0  # particle_boxes adds grow = 0.0
    _pad_into(t0, t1, 0, qs[p, 0] - r, qs[p, 1] - r, qs[p, 0] + r, qs[p, 1] + r)
    a0, a1, b0, b1 = t0[0, 0], t0[0, 1], t1[0, 0], t1[0, 1]
    _pad_into(t0, t1, 0, qe[p, 0] - r, qe[p, 1] - r, qe[p, 0] + r, qe[p, 1] + r)
    lo[p, 0] = min(a0, t0[0, 0])
    lo[p, 1] = min(a1, t0[0, 1])
    hi[p, 0] = max(b0, t1[0, 0])
    hi[p, 1] = max(b1, t1[0, 1])


@_jit
def _edge_box(X: FloatArray, edges: IntArray, edge_radii: FloatArray, e: int,
              lo: FloatArray, hi: FloatArray, k: int) -> None:
    a, b = edges[e, 0], edges[e, 1]
    r = edge_radii[e] + 0.0
    _pad_into(lo, hi, k, min(X[a, 0], X[b, 0]) - r, min(X[a, 1], X[b, 1]) - r,
              max(X[a, 0], X[b, 0]) + r, max(X[a, 1], X[b, 1]) + r)


@_jit
def _edge_swept(qs: FloatArray, qe: FloatArray, edges: IntArray, edge_radii: FloatArray,
                e: int, elo: FloatArray, ehi: FloatArray, t0: FloatArray,
                t1: FloatArray) -> None:
    _edge_box(qs, edges, edge_radii, e, t0, t1, 0)
    a0, a1, b0, b1 = t0[0, 0], t0[0, 1], t1[0, 0], t1[0, 1]
    _edge_box(qe, edges, edge_radii, e, t0, t1, 0)
    elo[e, 0] = min(a0, t0[0, 0])
    elo[e, 1] = min(a1, t0[0, 1])
    ehi[e, 0] = max(b0, t1[0, 0])
    ehi[e, 1] = max(b1, t1[0, 1])


@_jit
def swept_boxes(qs: FloatArray, qe: FloatArray, radii: FloatArray, edges: IntArray,
                edge_radii: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Boxes swept over the step by particles (lo, hi: (N, 2)) and edges (elo, ehi: (E, 2))."""
    n, ne = qs.shape[0], edges.shape[0]
    lo, hi = np.empty((n, 2)), np.empty((n, 2))
    elo, ehi = np.empty((ne, 2)), np.empty((ne, 2))
    t0, t1 = np.empty((1, 2)), np.empty((1, 2))
    for p in range(n):
        _particle_swept(qs, qe, radii, p, lo, hi, t0, t1)
    for e in range(ne):
        _edge_swept(qs, qe, edges, edge_radii, e, elo, ehi, t0, t1)
    return lo, hi, elo, ehi


@_jit
def boxes_at(X: FloatArray, radii: FloatArray, edges: IntArray, edge_radii: FloatArray,
              grow: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """particle_boxes and edge_boxes at positions X, radii + grow."""
    n, ne = X.shape[0], edges.shape[0]
    lo, hi = np.empty((n, 2)), np.empty((n, 2))
    elo, ehi = np.empty((ne, 2)), np.empty((ne, 2))
    for p in range(n):
        r = radii[p] + grow
        _pad_into(lo, hi, p, X[p, 0] - r, X[p, 1] - r, X[p, 0] + r, X[p, 1] + r)
    for e in range(ne):
        a, b = edges[e, 0], edges[e, 1]
        r = edge_radii[e] + grow
        _pad_into(elo, ehi, e, min(X[a, 0], X[b, 0]) - r, min(X[a, 1], X[b, 1]) - r,
                  max(X[a, 0], X[b, 0]) + r, max(X[a, 1], X[b, 1]) + r)
    return lo, hi, elo, ehi


# --------------------------------------------------------------------------- broad phase
@_jit
def _cell_index(v: float, origin: float, h: float, cells: int) -> int:
    c = int(math.floor((v - origin) / h))
    return min(max(c, 0), cells - 1)


@_jit
def _box_cells(lo: FloatArray, hi: FloatArray, ox: float, oy: float, h: float, nx: int,
               ny: int) -> tuple[IntArray, NDArray[np.bool_]]:
    """Each box's cells (K, 4) (x0, x1, y0, y1), and whether it spans more than
    ``_MAX_CELLS`` of them (such boxes are tested against everything instead)."""
    K = lo.shape[0]
    r = np.empty((K, 4), np.int64)
    big = np.empty(K, np.bool_)
    for k in range(K):
        r[k, 0], r[k, 1] = _cell_index(lo[k, 0], ox, h, nx), _cell_index(hi[k, 0], ox, h, nx)
        r[k, 2], r[k, 3] = _cell_index(lo[k, 1], oy, h, ny), _cell_index(hi[k, 1], oy, h, ny)
        big[k] = (r[k, 1] - r[k, 0] + 1) * (r[k, 3] - r[k, 2] + 1) > _MAX_CELLS
    return r, big


@_jit
def _fill_grid(r: IntArray, big: NDArray[np.bool_], nx: int, ny: int
               ) -> tuple[IntArray, IntArray]:
    """CSR of the cells (nx * ny + 1 starts, members) holding the boxes that are not big,
    each cell's members in index order."""
    start = np.zeros(nx * ny + 1, np.int64)
    for k in range(r.shape[0]):
        if big[k]:
            continue
        for cx in range(r[k, 0], r[k, 1] + 1):
            for cy in range(r[k, 2], r[k, 3] + 1):
                start[cx * ny + cy + 1] += 1
    for c in range(nx * ny):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    members = np.empty(start[-1], np.int64)
    for k in range(r.shape[0]):  # ascending, so every cell lists its boxes in index order
        if big[k]:
            continue
        for cx in range(r[k, 0], r[k, 1] + 1):
            for cy in range(r[k, 2], r[k, 3] + 1):
                c = cx * ny + cy
                members[fill[c]] = k
                fill[c] += 1
    return start, members


@_jit
def _grid_params(p_lo: FloatArray, p_hi: FloatArray, e_lo: FloatArray, e_hi: FloatArray
                 ) -> tuple[float, float, float, int, int]:
    """(origin x, origin y, cell side h, cells along x, along y) of a uniform grid over the
    finite boxes: h the 90th percentile of the boxes' extents, coarsened so that the dense
    grid has at most ~4 cells per box. Only speed depends on these (the pairs found do not)."""
    n, ne = p_lo.shape[0], e_lo.shape[0]
    tot = n + ne
    ext = np.empty(tot)
    ox, oy, mx, my = _INF, _INF, -_INF, -_INF
    m = 0
    for k in range(tot):
        lx, ly, hx, hy = ((p_lo[k, 0], p_lo[k, 1], p_hi[k, 0], p_hi[k, 1]) if k < n else
                          (e_lo[k - n, 0], e_lo[k - n, 1], e_hi[k - n, 0], e_hi[k - n, 1]))
        if not (math.isfinite(lx) and math.isfinite(ly) and math.isfinite(hx)
                and math.isfinite(hy)):
            continue  # (only the continuous-time re-tests see these: tested against all)
        ext[m] = max(hx - lx, hy - ly)
        m += 1
        ox, oy, mx, my = min(ox, lx), min(oy, ly), max(mx, hx), max(my, hy)
    if m == 0:
        return 0.0, 0.0, 1.0, 1, 1
    span = max(mx - ox, my - oy)
    q = int(0.9 * (m - 1))  # the 90th percentile (np.percentile is slow on equal values)
    h = max(np.partition(ext[:m], q)[q], 1e-9 * span, 1e-300)
    h = max(h, span / math.sqrt(4.0 * m + 1024.0))  # a dense grid of bounded size
    nx = min(int((mx - ox) / h) + 1, 1 << 20)
    ny = min(int((my - oy) / h) + 1, 1 << 20)
    if nx * ny > 16 * m + 4096:  # (only for degenerate sizes) fewer, bigger cells
        s = math.sqrt(nx * ny / (16.0 * m + 4096.0)) + 1.0
        h *= s
        nx, ny = int((mx - ox) / h) + 1, int((my - oy) / h) + 1
    return ox, oy, h, nx, ny


@_jit
def _push(buf: IntArray, used: int, value: int) -> tuple[IntArray, int]:
    """``buf`` with ``value`` in row ``used`` (grown when full), and ``used + 1``."""
    buf = _grow(buf, used)
    buf[used] = value
    return buf, used + 1


@_jit
def _overlapping(i: int, p_lo: FloatArray, p_hi: FloatArray, pr: IntArray, big: bool,
                 o_lo: FloatArray, o_hi: FloatArray, orows: IntArray, start: IntArray,
                 members: IntArray, bigs: IntArray, above: bool, ny: int,
                 found: IntArray) -> tuple[IntArray, int]:
    """The boxes of another set (``o_lo``/``o_hi``, their cell ranges ``orows``, gridded as
    ``start``/``members`` but for ``bigs``) that overlap particle i's box, each once, into
    ``found`` (unsorted); with ``above`` the other set is the particles and only j > i count.
    ``big``: i's box is too big for the grid (tested against everything). Returns
    ``found`` (maybe grown) and the count."""
    m = 0
    if big:
        for j in range(i + 1 if above else 0, o_lo.shape[0]):
            if _overlap(p_lo, p_hi, i, o_lo, o_hi, j):
                found, m = _push(found, m, j)
        return found, m
    x0, y0 = pr[i, 0], pr[i, 2]
    for cx in range(x0, pr[i, 1] + 1):
        for cy in range(y0, pr[i, 3] + 1):
            c = cx * ny + cy
            q, first = start[c + 1] - 1, start[c]
            while q >= first:
                j = members[q]
                q -= 1
                if above and j <= i:  # members ascend: the j > i are last
                    break
                # A pair of small boxes is taken in the cell of their intersection's
                # lower-left corner only.
                if ((cx == max(x0, orows[j, 0])) & (cy == max(y0, orows[j, 2]))
                        & _overlap(p_lo, p_hi, i, o_lo, o_hi, j)):
                    found, m = _push(found, m, j)
    for j in bigs:
        if (not above or j > i) and _overlap(p_lo, p_hi, i, o_lo, o_hi, j):
            found, m = _push(found, m, j)
    return found, m


@_jit
def grid_pairs(p_lo: FloatArray, p_hi: FloatArray, e_lo: FloatArray, e_hi: FloatArray,
               edges: IntArray) -> tuple[IntArray, IntArray]:
    """Every pair with overlapping (closed) boxes: ``pp`` (K, 2) with i < j and ``pe``
    (L, 2) (particle, edge) with the particle not an end of the edge, both sorted by rows,
    exactly the pairs of ``broadphase.grid``/``allpairs``. Boxes must be finite.

    Cells of side h (the 90th percentile of the boxes' extents, coarsened so that the dense
    grid has at most ~4 cells per box); boxes spanning more than ``_MAX_CELLS`` cells are
    tested against everything instead.
    """
    n, ne = p_lo.shape[0], e_lo.shape[0]
    pp = np.empty((0, 2), np.int64)
    pe = np.empty((0, 2), np.int64)
    if n == 0:
        return pp, pe
    ox, oy, h, nx, ny = _grid_params(p_lo, p_hi, e_lo, e_hi)
    pr, pbig = _box_cells(p_lo, p_hi, ox, oy, h, nx, ny)
    er, ebig = _box_cells(e_lo, e_hi, ox, oy, h, nx, ny)
    pbigs, ebigs = np.flatnonzero(pbig), np.flatnonzero(ebig)
    pstart, pmem = _fill_grid(pr, pbig, nx, ny)
    estart, emem = _fill_grid(er, ebig, nx if ne else 0, ny)  # (no cells without edges)
    # A pair of small boxes is taken in one cell only: the one holding the lower-left
    # corner of their intersection, (max of the x0s, max of the y0s) since the cell index
    # is monotone in the coordinate (`_overlapping`).
    npp, npe = 0, 0
    pp = np.empty((4 * n + 16, 2), np.int64)
    pe = np.empty((16, 2), np.int64)
    found = np.empty(64, np.int64)
    for i in range(n):
        # Particle pairs (i, j > i).
        found, m = _overlapping(i, p_lo, p_hi, pr, pbig[i], p_lo, p_hi, pr, pstart, pmem, pbigs, True, ny, found)
        _sort_small(found, m)
        if npp + m > pp.shape[0]:
            pp = _grow_to(pp, npp + m)
        for k in range(m):
            pp[npp, 0], pp[npp, 1] = i, found[k]
            npp += 1
        if ne == 0:
            continue
        # Particle-edge pairs (i, e), i not an end of e.
        found, m = _overlapping(i, p_lo, p_hi, pr, pbig[i], e_lo, e_hi, er, estart, emem, ebigs, False, ny, found)
        _sort_small(found, m)
        if npe + m > pe.shape[0]:
            pe = _grow_to(pe, npe + m)
        for k in range(m):
            e = found[k]
            if edges[e, 0] == i or edges[e, 1] == i:
                continue
            pe[npe, 0], pe[npe, 1] = i, e
            npe += 1
    return pp[:npp].copy(), pe[:npe].copy()


# --------------------------------------------------------------------------- polynomials
@_jit
def _evaluate(c: FloatArray, n: int, t: float) -> float:
    """polynomial.evaluate of c[:n] (Horner, highest coefficient first)."""
    r = 0.0
    for k in range(n):
        r = r * t + c[k]
    return r


@_jit
def _polish(c: FloatArray, n: int, dc: FloatArray, r: float) -> float:
    """polynomial._polish: up to 3 Newton steps, kept while |p| shrinks."""
    deg = n - 1
    for k in range(n - 1):
        dc[k] = c[k] * float(deg - k)
    p = _evaluate(c, n, r)
    for _ in range(3):
        d = _evaluate(dc, n - 1, r)
        if p == 0.0 or d == 0.0 or not math.isfinite(d):
            break
        r2 = r - p / d
        p2 = _evaluate(c, n, r2)
        if not abs(p2) < abs(p):
            break
        r, p = r2, p2
    return r


@_jit
def _real_roots(c: FloatArray, n: int, roots: FloatArray, work: FloatArray) -> int:
    """polynomial.real_roots of c[:n] into ``roots`` (sorted); returns their number."""
    k = 0
    while k < n and c[k] == 0.0:
        k += 1
    m = n - k
    if m < 2:
        return 0
    for q in range(m):
        work[q] = c[k + q]
    if m == 2:
        roots[0] = -work[1] / work[0]
        return 1
    if m == 3:
        a, b, cc = work[0], work[1], work[2]
        disc = b * b - 4.0 * a * cc
        if disc < 0.0:
            if math.sqrt(-disc) / (2.0 * abs(a)) < _IMAG_TOL:
                roots[0] = -b / (2.0 * a)
                roots[1] = roots[0]
                return 2
            return 0
        q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
        if q == 0.0:
            roots[0], roots[1] = 0.0, 0.0
            return 2
        r1, r2 = q / a, cc / q
        roots[0], roots[1] = (r2, r1) if r2 < r1 else (r1, r2)
        return 2
    # the companion matrix's eigenvalues (LAPACK's complex solver: round-off differences)
    deg = m - 1
    C = np.zeros((deg, deg), np.complex128)
    for q in range(deg):
        C[0, q] = -work[q + 1] / work[0]
    for q in range(1, deg):
        C[q, q - 1] = 1.0
    z = np.linalg.eigvals(C)
    cnt = 0
    dc = np.empty(m)
    for q in range(deg):
        if abs(z[q].imag) < _IMAG_TOL:
            roots[cnt] = _polish(work, m, dc, z[q].real)
            cnt += 1
    _sort_small(roots, cnt)
    return cnt


@_jit
def _consolidate(s: FloatArray, e: FloatArray, n: int) -> int:
    """polynomial._consolidate in place on (s, e)[:n]: sorted by (s, e), merged."""
    for k in range(1, n):  # insertion sort by (s, e), as sorted() orders tuples
        xs, xe = s[k], e[k]
        j = k - 1
        while j >= 0 and (s[j] > xs or (s[j] == xs and e[j] > xe)):
            s[j + 1], e[j + 1] = s[j], e[j]
            j -= 1
        s[j + 1], e[j + 1] = xs, xe
    m = 0
    for k in range(n):
        if m > 0 and s[k] <= e[m - 1]:
            e[m - 1] = _pmax(e[m - 1], e[k])
        else:
            s[m], e[m] = s[k], e[k]
            m += 1
    return m


@_jit
def _positive_intervals(c: FloatArray, n: int, s: FloatArray, e: FloatArray,
                        roots: FloatArray, work: FloatArray) -> int:
    """polynomial.positive_intervals of c[:n] into (s, e); returns their number."""
    if n == 0:
        return 0
    if n == 1:
        if c[0] > 0:
            s[0], e[0] = -_INF, _INF
            return 1
        return 0
    nr = _real_roots(c, n, roots, work)
    if nr == 0:
        if _evaluate(c, n, 0.0) > 0:
            s[0], e[0] = -_INF, _INF
            return 1
        return 0
    m = 0
    last = nr - 1
    for k in range(nr):
        r = roots[k]
        if k == 0 and _evaluate(c, n, r - 1.0) > 0:
            s[m], e[m] = -_INF, r
            m += 1
        if k == last and _evaluate(c, n, r + 1.0) > 0:
            s[m], e[m] = r, _INF
            m += 1
        if k < last and _evaluate(c, n, 0.5 * (r + roots[k + 1])) > 0:
            s[m], e[m] = r, roots[k + 1]
            m += 1
    return _consolidate(s, e, m)


@_jit
def _next_time(s: FloatArray, e: FloatArray, n: int, t: float, t_max: float) -> float:
    """polynomial._next_time over the intervals with start <= t_max."""
    for k in range(n):
        if not s[k] <= t_max:
            continue
        if e[k] <= t:
            continue
        return t if s[k] <= t else s[k]
    return _INF


@_jit
def _first_time(polys: FloatArray, lens: IntArray, npoly: int) -> float:
    """polynomial.first_time(polys, 1.0) of polys[k, :lens[k]] (k < npoly)."""
    s, e = np.empty(8), np.empty(8)
    is_, ie = np.empty(64), np.empty(64)
    ts, te = np.empty(64), np.empty(64)
    roots, work = np.empty(8), np.empty(8)
    ni = -1
    for k in range(npoly):
        m = _positive_intervals(polys[k], lens[k], s, e, roots, work)
        if _next_time(s, e, m, 0.0, 1.0) > 1.0:
            return _INF
        if ni < 0:
            for q in range(m):
                is_[q], ie[q] = s[q], e[q]
            ni = m
        else:  # polynomial.intersect
            cnt = 0
            for a in range(ni):
                for b in range(m):
                    if s[b] <= ie[a] and is_[a] <= e[b]:
                        ts[cnt], te[cnt] = _pmax(is_[a], s[b]), _pmin(ie[a], e[b])
                        cnt += 1
            ni = _consolidate(ts, te, cnt)
            for q in range(ni):
                is_[q], ie[q] = ts[q], te[q]
    if ni < 0:
        return _INF
    return _next_time(is_, ie, ni, 0.0, _INF)


# polynomial products and sums over fixed-size arrays (highest coefficient first), in the
# order ccd._mul/_add/_scale compute them
@_jit
def _mul(p: FloatArray, q: FloatArray) -> FloatArray:
    out = np.zeros(len(p) + len(q) - 1)
    for a in range(len(p)):
        for b in range(len(q)):
            out[a + b] += p[a] * q[b]
    return out


@_jit
def _add2(p: FloatArray, q: FloatArray) -> FloatArray:
    n = max(len(p), len(q))
    out = np.zeros(n)
    for k in range(len(p)):
        out[n - len(p) + k] += p[k]
    for k in range(len(q)):
        out[n - len(q) + k] += q[k]
    return out


@_jit
def _add3(p: FloatArray, q: FloatArray, r: FloatArray) -> FloatArray:
    n = max(len(p), len(q), len(r))
    out = np.zeros(n)
    for k in range(len(p)):
        out[n - len(p) + k] += p[k]
    for k in range(len(q)):
        out[n - len(q) + k] += q[k]
    for k in range(len(r)):
        out[n - len(r) + k] += r[k]
    return out


@_jit
def _scale(s: float, p: FloatArray) -> FloatArray:
    out = np.empty(len(p))
    for k in range(len(p)):
        out[k] = s * p[k]
    return out


@_jit
def _dot(ax: float, ay: float, bx: float, by: float) -> float:
    return ax * bx + ay * by


@_jit
def _pe_polys(x1: float, y1: float, x2: float, y2: float, x3: float, y3: float, d1x: float,
              d1y: float, d2x: float, d2y: float, d3x: float, d3y: float, r: float,
              polys: FloatArray, lens: IntArray) -> None:
    """ccd.pe_polynomials into polys[0:4] (lengths 5, 3, 3, 6)."""
    s0x, s0y, wx, wy = x3 - x2, y3 - y2, d3x - d2x, d3y - d2y
    p0x, p0y, qx, qy = x2 - x1, y2 - y1, d2x - d1x, d2y - d1y
    ux, uy = -qx, -qy
    A = np.array([_dot(ux, uy, wx, wy), -_dot(p0x, p0y, wx, wy) + _dot(ux, uy, s0x, s0y),
                  -_dot(p0x, p0y, s0x, s0y)])
    G = np.array([_dot(wx, wy, wx, wy), 2.0 * _dot(s0x, s0y, wx, wy), _dot(s0x, s0y, s0x, s0y)])
    D = np.array([_dot(qx, qy, qx, qy), 2.0 * _dot(qx, qy, p0x, p0y), _dot(p0x, p0y, p0x, p0y)])
    ov = _add3(_mul(A, A), _scale(-1.0, _mul(D, G)), _scale(r * r, G))
    p1x, p1y, q1x, q1y = x1 - x3, y1 - y3, d1x - d3x, d1y - d3y
    p2x, p2y, q2x, q2y = x2 - x3, y2 - y3, d2x - d3x, d2y - d3y
    left = np.array([_dot(q1x, q1y, q2x, q2y),
                     _dot(q1x, q1y, p2x, p2y) + _dot(p1x, p1y, q2x, q2y),
                     _dot(p1x, p1y, p2x, p2y)])
    u_e21 = np.array([_dot(ux, uy, qx, qy), _dot(ux, uy, p0x, p0y)])
    u_e32 = np.array([_dot(ux, uy, wx, wy), _dot(ux, uy, s0x, s0y)])
    w_e21 = np.array([_dot(wx, wy, qx, qy), _dot(wx, wy, p0x, p0y)])
    w_e32 = np.array([_dot(wx, wy, wx, wy), _dot(wx, wy, s0x, s0y)])
    GA = _mul(G, A)
    ap = _add3(_mul(_mul(G, G), u_e21), _mul(GA, _add2(u_e32, _scale(-1.0, w_e21))),
               _scale(-1.0, _mul(_mul(A, A), w_e32)))
    polys[0, :5] = ov
    polys[1, :3] = A
    polys[2, :3] = left
    polys[3, :6] = ap
    lens[0], lens[1], lens[2], lens[3] = 5, 3, 3, 6


# --------------------------------------------------------------------------- one pair
@_jit
def _detect(qs: FloatArray, qe: FloatArray, radii: FloatArray, edges: IntArray,
            edge_radii: FloatArray, hp_points: FloatArray, hp_normals: FloatArray, kind: int,
            i: int, o: int, polys: FloatArray, lens: IntArray) -> tuple[float, float, float]:
    """ccd.detect: (t, nx, ny) of the pair's first contact, t = inf for none."""
    x1, y1 = qs[i, 0], qs[i, 1]
    d1x, d1y = qe[i, 0] - qs[i, 0], qe[i, 1] - qs[i, 1]
    if kind == PP:
        x2, y2 = qs[o, 0], qs[o, 1]
        d2x, d2y = qe[o, 0] - qs[o, 0], qe[o, 1] - qs[o, 1]
        r = radii[i] + radii[o]
        dx, dy = x2 - x1, y2 - y1
        ux, uy = d2x - d1x, d2y - d1y
        uu = _dot(ux, uy, ux, uy)
        polys[0, 0], polys[0, 1] = -uu, -2.0 * _dot(ux, uy, dx, dy)
        polys[0, 2] = r * r - _dot(dx, dy, dx, dy)
        polys[1, 0], polys[1, 1] = -uu, -_dot(ux, uy, dx, dy)
        lens[0], lens[1] = 3, 2
        t = _first_time(polys, lens, 2)
        if not t <= 1.0:
            return _INF, 0.0, 0.0
        return t, (x2 + t * d2x) - (x1 + t * d1x), (y2 + t * d2y) - (y1 + t * d1y)
    if kind == PE:
        a, b = edges[o, 0], edges[o, 1]
        x2, y2 = qs[a, 0], qs[a, 1]
        d2x, d2y = qe[a, 0] - qs[a, 0], qe[a, 1] - qs[a, 1]
        x3, y3 = qs[b, 0], qs[b, 1]
        d3x, d3y = qe[b, 0] - qs[b, 0], qe[b, 1] - qs[b, 1]
        r = radii[i] + edge_radii[o]
        _pe_polys(x1, y1, x2, y2, x3, y3, d1x, d1y, d2x, d2y, d3x, d3y, r, polys, lens)
        t = _first_time(polys, lens, 4)
        if not t <= 1.0:
            return _INF, 0.0, 0.0
        p1x, p1y = x1 + t * d1x, y1 + t * d1y
        p2x, p2y = x2 + t * d2x, y2 + t * d2y
        p3x, p3y = x3 + t * d3x, y3 + t * d3y
        ex, ey = p3x - p2x, p3y - p2y
        alpha = _dot(p1x - p2x, p1y - p2y, ex, ey) / _dot(ex, ey, ex, ey)
        nx, ny = p2x + alpha * ex - p1x, p2y + alpha * ey - p1y
        if nx == 0.0 and ny == 0.0:
            return _INF, 0.0, 0.0
        return t, nx, ny
    px, py = hp_points[o, 0], hp_points[o, 1]
    hx, hy = hp_normals[o, 0], hp_normals[o, 1]
    r = radii[i]
    s = _dot(px - x1, py - y1, hx, hy)
    w = _dot(d1x, d1y, hx, hy)
    polys[0, 0], polys[0, 1] = -w * w, 2.0 * s * w
    polys[0, 2] = r * r * _dot(hx, hy, hx, hy) - s * s
    polys[1, 0], polys[1, 1] = -w * w, s * w
    lens[0], lens[1] = 3, 2
    t = _first_time(polys, lens, 2)
    if not t <= 1.0:
        return _INF, 0.0, 0.0
    sc = _dot((px - x1) - t * d1x, (py - y1) - t * d1y, hx, hy) / _dot(hx, hy, hx, hy)
    return t, sc * hx, sc * hy


@_jit
def _respond(qs: FloatArray, qe: FloatArray, qe_out: FloatArray, v_out: FloatArray,
             edges: IntArray, fixed: NDArray[np.bool_], M: FloatArray, kind: int, i: int,
             o: int, t: float, nx: float, ny: float, dt: float, cfactor: float,
             moved: IntArray) -> int:
    """ccd.apply_response: the Theme 2 impulse from (qe - qs)/dt, added to ``v_out`` and dt
    times to ``qe_out``; the changed particles go to ``moved`` (their number returned)."""
    ln = math.sqrt(nx * nx + ny * ny)
    hx, hy = nx / ln, ny / ln
    c2 = 2.0 * cfactor
    who = np.empty(3, np.int64)
    dvx, dvy = np.empty(3), np.empty(3)
    if kind == PP:
        nw = 2
        who[0], who[1] = i, o
        u1x, u1y = (qe[i, 0] - qs[i, 0]) / dt, (qe[i, 1] - qs[i, 1]) / dt
        u2x, u2y = (qe[o, 0] - qs[o, 0]) / dt, (qe[o, 1] - qs[o, 1]) / dt
        num = c2 * _dot(u2x - u1x, u2y - u1y, hx, hy)
        M1, M2 = M[i], M[o]
        d1 = 0.0 if math.isinf(M1) else num / (1.0 + M1 / M2)
        d2 = 0.0 if math.isinf(M2) else num / (M2 / M1 + 1.0)
        dvx[0], dvy[0] = d1 * hx, d1 * hy
        dvx[1], dvy[1] = -d2 * hx, -d2 * hy
    elif kind == PE:
        nw = 3
        a, b = edges[o, 0], edges[o, 1]
        who[0], who[1], who[2] = i, a, b
        ux, uy = np.empty(3), np.empty(3)
        xx, xy = np.empty(3), np.empty(3)
        tdt = t * dt
        for k in range(3):
            p = who[k]
            ux[k] = (qe[p, 0] - qs[p, 0]) / dt
            uy[k] = (qe[p, 1] - qs[p, 1]) / dt
            xx[k] = qs[p, 0] + tdt * ux[k]
            xy[k] = qs[p, 1] + tdt * uy[k]
        ex, ey = xx[2] - xx[1], xy[2] - xy[1]
        al = _dot(xx[0] - xx[1], xy[0] - xy[1], ex, ey) / _dot(ex, ey, ex, ey)
        al = _pmin(1.0, _pmax(0.0, al))
        if al != al:  # max(0.0, nan) is 0.0 in the numpy path
            al = 0.0
        uex, uey = ux[1] + al * (ux[2] - ux[1]), uy[1] + al * (uy[2] - uy[1])
        num = c2 * _dot(uex - ux[0], uey - uy[0], hx, hy)
        bb = 1.0 - al
        M1, M2, M3 = M[i], M[a], M[b]
        d1 = 0.0 if math.isinf(M1) else num / (1.0 + bb * bb * M1 / M2 + al * al * M1 / M3)
        d2 = 0.0 if math.isinf(M2) else bb * num / (M2 / M1 + bb * bb + al * al * M2 / M3)
        d3 = 0.0 if math.isinf(M3) else al * num / (M3 / M1 + bb * bb * M3 / M2 + al * al)
        dvx[0], dvy[0] = d1 * hx, d1 * hy
        dvx[1], dvy[1] = -d2 * hx, -d2 * hy
        dvx[2], dvy[2] = -d3 * hx, -d3 * hy
    else:
        nw = 1
        who[0] = i
        u1x, u1y = (qe[i, 0] - qs[i, 0]) / dt, (qe[i, 1] - qs[i, 1]) / dt
        d = 0.0 if math.isinf(M[i]) else c2 * _dot(u1x, u1y, hx, hy)
        dvx[0], dvy[0] = -d * hx, -d * hy
    cnt = 0
    for k in range(nw):
        p = who[k]
        if not fixed[p]:
            v_out[p, 0] += dvx[k]
            v_out[p, 1] += dvy[k]
            qe_out[p, 0] += dt * dvx[k]
            qe_out[p, 1] += dt * dvy[k]
            moved[cnt] = p
            cnt += 1
    return cnt


# --------------------------------------------------------------------------- distance bounds
@_jit
def _pp_may_touch(qs: FloatArray, qe: FloatArray, radii: FloatArray, i: int, j: int) -> bool:
    """ccd._pp_may_touch of one pair."""
    d0x, d0y = qs[j, 0] - qs[i, 0], qs[j, 1] - qs[i, 1]
    ux = (qe[j, 0] - qs[j, 0]) - (qe[i, 0] - qs[i, 0])
    uy = (qe[j, 1] - qs[j, 1]) - (qe[i, 1] - qs[i, 1])
    uu = _dot(ux, uy, ux, uy)
    t = 0.0
    if uu > 0:
        t = min(max(-_dot(d0x, d0y, ux, uy) / uu, 0.0), 1.0)
    mx, my = d0x + t * ux, d0y + t * uy
    dmin = math.sqrt(_dot(mx, my, mx, my))
    r = radii[i] + radii[j]
    return dmin < r * (1 + _MARGIN_REL) + _MARGIN_ABS * (1 + math.sqrt(_dot(d0x, d0y, d0x, d0y)))


@_jit
def _closest_dist(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """|closest point of segment a-b - p| as geometry.segment_closest computes it."""
    abx, aby = bx - ax, by - ay
    al = _dot(px - ax, py - ay, abx, aby) / _dot(abx, aby, abx, aby)
    al = np.fmin(1.0, np.fmax(0.0, al))
    cx, cy = ax + al * abx - px, ay + al * aby - py
    return math.sqrt(_dot(cx, cy, cx, cy))


@_jit
def _pe_may_touch(qs: FloatArray, qe: FloatArray, radii: FloatArray, edges: IntArray,
                  edge_radii: FloatArray, i: int, e: int) -> bool:
    """ccd._pe_may_touch of one pair: sampled distances and the speed bound."""
    a, b = edges[e, 0], edges[e, 1]
    d1x, d1y = qe[i, 0] - qs[i, 0], qe[i, 1] - qs[i, 1]
    d2x, d2y = qe[a, 0] - qs[a, 0], qe[a, 1] - qs[a, 1]
    d3x, d3y = qe[b, 0] - qs[b, 0], qe[b, 1] - qs[b, 1]
    speed = (math.sqrt(_dot(d1x, d1y, d1x, d1y))
             + max(math.sqrt(_dot(d2x, d2y, d2x, d2y)), math.sqrt(_dot(d3x, d3y, d3x, d3y))))
    r = radii[i] + edge_radii[e]
    lower = _INF
    prev = 0.0
    for k in range(_SAMPLES + 1):
        t = k / _SAMPLES
        px, py = qs[i, 0] + t * d1x, qs[i, 1] + t * d1y
        d = _closest_dist(px, py, qs[a, 0] + t * d2x, qs[a, 1] + t * d2y,
                          qs[b, 0] + t * d3x, qs[b, 1] + t * d3y)
        if k > 0:
            lower = min(lower, 0.5 * (prev + d - speed / _SAMPLES))
        prev = d
    scale = 1 + math.sqrt(_dot(qs[i, 0], qs[i, 1], qs[i, 0], qs[i, 1])) + speed
    return not (lower >= r * (1 + _MARGIN_REL) + _MARGIN_ABS * scale)


@_jit
def _hp_near(qs: FloatArray, qe: FloatArray, radii: FloatArray, unit: FloatArray,
             off: FloatArray, p: int, h: int) -> bool:
    """ccd._halfplane_pairs' test of particle p against halfplane h."""
    ds = qs[p, 0] * unit[h, 0] + qs[p, 1] * unit[h, 1] - off[h]
    de = qe[p, 0] * unit[h, 0] + qe[p, 1] * unit[h, 1] - off[h]
    r = radii[p] * (1 + _MARGIN_REL) + _MARGIN_ABS * (1 + abs(ds) + abs(de))
    return min(ds, de) < r and max(ds, de) > -r


@_jit
def _unit_normals(hp_points: FloatArray, hp_normals: FloatArray) -> tuple[FloatArray, FloatArray]:
    nh = hp_points.shape[0]
    unit, off = np.empty((nh, 2)), np.empty(nh)
    for h in range(nh):
        ln = math.sqrt(_dot(hp_normals[h, 0], hp_normals[h, 1], hp_normals[h, 0],
                            hp_normals[h, 1]))
        unit[h, 0], unit[h, 1] = hp_normals[h, 0] / ln, hp_normals[h, 1] / ln
        off[h] = hp_points[h, 0] * unit[h, 0] + hp_points[h, 1] * unit[h, 1]
    return unit, off


@_jit
def _initial_keys(qs: FloatArray, qe: FloatArray, radii: FloatArray, edges: IntArray,
                  edge_radii: FloatArray, hp_points: FloatArray, hp_normals: FloatArray,
                  pp: IntArray, pe: IntArray, W: int) -> IntArray:
    """ccd.swept_pairs after the broad phase: the keys of every pair that may touch, sorted
    (pp and pe are sorted by rows, so a merge by particle gives the visiting order)."""
    n, nh = qs.shape[0], hp_points.shape[0]
    unit, off = _unit_normals(hp_points, hp_normals)
    keys = np.empty(len(pp) + len(pe) + 16, np.int64)
    m, a, b = 0, 0, 0
    for i in range(n):
        while a < len(pp) and pp[a, 0] == i:
            j = pp[a, 1]
            if _pp_may_touch(qs, qe, radii, i, j):
                keys = _grow(keys, m)
                keys[m] = (i * 3 + PP) * W + j
                m += 1
            a += 1
        while b < len(pe) and pe[b, 0] == i:
            e = pe[b, 1]
            if _pe_may_touch(qs, qe, radii, edges, edge_radii, i, e):
                keys = _grow(keys, m)
                keys[m] = (i * 3 + PE) * W + e
                m += 1
            b += 1
        for h in range(nh):
            if _hp_near(qs, qe, radii, unit, off, i, h):
                keys = _grow(keys, m)
                keys[m] = (i * 3 + PH) * W + h
                m += 1
    return keys[:m].copy()


# --------------------------------------------------------------------------- moving boxes
# The continuous-time re-tests ask, after each response, which boxes overlap the moved
# particles' new sweeps. A uniform grid of linked cell lists answers that without a pass
# over every box: an object stays entered in every cell of each range it has had (a stale
# entry only costs a box test), and objects whose box is not finite or spans more than
# _MAX_CELLS cells sit in a list tested every time. Grid state (one per kind of object):
# head (cells,) first entry or -1; nxt, obj (entries,) the lists; reg (K, 4) the range
# (x0, x1, y0, y1) the object is entered in; inbig (K,); bigs (B,); meta (2,) = (entries
# used, B used).
@_jit
def _range_of(lo: FloatArray, hi: FloatArray, k: int, ox: float, oy: float, h: float,
              nx: int, ny: int, r: IntArray) -> bool:
    """The cells (x0, x1, y0, y1) of box k into ``r``; False where the box is not finite or
    spans more than ``_MAX_CELLS`` cells (then it is tested against everything)."""
    lx, ly, hx, hy = lo[k, 0], lo[k, 1], hi[k, 0], hi[k, 1]
    if not (math.isfinite(lx) and math.isfinite(ly) and math.isfinite(hx)
            and math.isfinite(hy)):
        return False
    r[0], r[1] = _cell_index(lx, ox, h, nx), _cell_index(hx, ox, h, nx)
    r[2], r[3] = _cell_index(ly, oy, h, ny), _cell_index(hy, oy, h, ny)
    return (r[1] - r[0] + 1) * (r[3] - r[2] + 1) <= _MAX_CELLS


@_jit
def _enter(head: IntArray, nxt: IntArray, obj: IntArray, meta: IntArray, reg: IntArray,
           inbig: NDArray[np.bool_], bigs: IntArray, lo: FloatArray, hi: FloatArray, k: int,
           ox: float, oy: float, h: float, nx: int, ny: int, r: IntArray
           ) -> tuple[IntArray, IntArray, IntArray]:
    """Keep object k findable after its box (lo, hi)[k] changed: entered in the cells of
    its new range it is not in yet, or listed as big. Returns (nxt, obj, bigs), grown."""
    if inbig[k]:
        return nxt, obj, bigs
    if not _range_of(lo, hi, k, ox, oy, h, nx, ny, r):
        inbig[k] = True
        bigs = _grow(bigs, meta[1])
        bigs[meta[1]] = k
        meta[1] += 1
        return nxt, obj, bigs
    for cx in range(r[0], r[1] + 1):
        for cy in range(r[2], r[3] + 1):
            if reg[k, 0] <= cx <= reg[k, 1] and reg[k, 2] <= cy <= reg[k, 3]:
                continue  # entered there already
            u = meta[0]
            nxt = _grow(nxt, u)
            obj = _grow(obj, u)
            c = cx * ny + cy
            obj[u], nxt[u] = k, head[c]
            head[c] = u
            meta[0] = u + 1
    reg[k, 0], reg[k, 1], reg[k, 2], reg[k, 3] = r[0], r[1], r[2], r[3]
    return nxt, obj, bigs


@_jit
def _cell_grid(lo: FloatArray, hi: FloatArray, ox: float, oy: float, h: float, nx: int,
               ny: int) -> tuple[IntArray, IntArray, IntArray, IntArray, IntArray,
                                 NDArray[np.bool_], IntArray]:
    """Grid state (head, nxt, obj, meta, reg, inbig, bigs) with every box of (lo, hi)
    (counted first, then entered: no array grows inside the loop)."""
    K = lo.shape[0]
    head = np.full(nx * ny, -1, np.int64)
    meta = np.zeros(2, np.int64)
    reg = np.empty((K, 4), np.int64)
    inbig = np.zeros(K, np.bool_)
    r = np.empty(4, np.int64)
    total = 0
    for k in range(K):
        if _range_of(lo, hi, k, ox, oy, h, nx, ny, r):
            total += (r[1] - r[0] + 1) * (r[3] - r[2] + 1)
        else:
            inbig[k] = True
            meta[1] += 1
    nxt = np.empty(total + K + 64, np.int64)  # room for the moves of a step
    obj = np.empty(total + K + 64, np.int64)
    bigs = np.empty(meta[1] + 16, np.int64)
    u, b = 0, 0
    for k in range(K):
        if inbig[k]:
            reg[k, 0], reg[k, 1], reg[k, 2], reg[k, 3] = 0, -1, 0, -1  # in no cell
            bigs[b] = k
            b += 1
            continue
        _range_of(lo, hi, k, ox, oy, h, nx, ny, r)
        for cx in range(r[0], r[1] + 1):
            for cy in range(r[2], r[3] + 1):
                c = cx * ny + cy
                obj[u], nxt[u] = k, head[c]
                head[c] = u
                u += 1
        reg[k, 0], reg[k, 1], reg[k, 2], reg[k, 3] = r[0], r[1], r[2], r[3]
    meta[0] = u
    return head, nxt, obj, meta, reg, inbig, bigs


@_jit
def _near(head: IntArray, nxt: IntArray, obj: IntArray, meta: IntArray, bigs: IntArray,
          count: int, qlo: FloatArray, qhi: FloatArray, q: int, ox: float, oy: float,
          h: float, nx: int, ny: int, r: IntArray, stamp: IntArray, mark: int,
          out: IntArray) -> tuple[IntArray, int]:
    """The objects (of ``count``) sharing a cell with box q of (qlo, qhi), and the big
    ones, each once (``stamp[k] = mark`` as it is taken): a superset of the objects whose
    box overlaps box q. Every object where box q itself is big. Returns (out, how many)."""
    m = 0
    if not _range_of(qlo, qhi, q, ox, oy, h, nx, ny, r):
        for k in range(count):
            out = _grow(out, m)
            out[m] = k
            m += 1
        return out, m
    for cx in range(r[0], r[1] + 1):
        for cy in range(r[2], r[3] + 1):
            u = head[cx * ny + cy]
            while u >= 0:
                k = obj[u]
                if stamp[k] != mark:
                    stamp[k] = mark
                    out = _grow(out, m)
                    out[m] = k
                    m += 1
                u = nxt[u]
    for b in range(meta[1]):
        k = bigs[b]
        if stamp[k] != mark:
            stamp[k] = mark
            out = _grow(out, m)
            out[m] = k
            m += 1
    return out, m


# --------------------------------------------------------------------------- the heap
@_jit
def _heap_push(heap: IntArray, size: int, key: int) -> IntArray:
    heap = _grow(heap, size)
    k = size
    heap[k] = key
    while k > 0:
        parent = (k - 1) >> 1
        if heap[parent] <= key:
            break
        heap[k] = heap[parent]
        k = parent
    heap[k] = key
    return heap


@_jit
def _heap_pop(heap: IntArray, size: int) -> int:
    """Removes and returns the smallest key (size is the count before the pop)."""
    top = heap[0]
    last = heap[size - 1]
    size -= 1
    k = 0
    while True:
        c = 2 * k + 1
        if c >= size:
            break
        if c + 1 < size and heap[c + 1] < heap[c]:
            c += 1
        if heap[c] >= last:
            break
        heap[k] = heap[c]
        k = c
    if size > 0:
        heap[k] = last
    return top


@_jit
def _in_sorted(a: IntArray, key: int) -> bool:
    k = np.searchsorted(a, key)
    return k < len(a) and a[k] == key


@_jit
def _edges_at(edges: IntArray, n: int) -> tuple[IntArray, IntArray]:
    """The edges touching each particle, ascending (as np.flatnonzero finds them), as CSR:
    particle p's are of_p[start[p]:start[p + 1]]."""
    ne = edges.shape[0]
    start = np.zeros(n + 1, np.int64)
    for e in range(ne):
        start[edges[e, 0] + 1] += 1
        if edges[e, 1] != edges[e, 0]:
            start[edges[e, 1] + 1] += 1
    for p in range(n):
        start[p + 1] += start[p]
    fill = start[:-1].copy()
    of_p = np.empty(start[-1], np.int64)
    for e in range(ne):
        of_p[fill[edges[e, 0]]] = e
        fill[edges[e, 0]] += 1
        if edges[e, 1] != edges[e, 0]:
            of_p[fill[edges[e, 1]]] = e
            fill[edges[e, 1]] += 1
    return start, of_p


@_jit
def ccd_sequential(qs: FloatArray, qe: FloatArray, v: FloatArray, radii: FloatArray,
                   edges: IntArray, edge_radii: FloatArray, hp_points: FloatArray,
                   hp_normals: FloatArray, fixed: NDArray[np.bool_], M: FloatArray,
                   lo: FloatArray, hi: FloatArray, elo: FloatArray, ehi: FloatArray,
                   pp: IntArray, pe: IntArray, dt: float, cfactor: float
                   ) -> tuple[IntArray, FloatArray]:
    """ContinuousTimeCollisions.handle after the broad phase (``pp``, ``pe`` of the swept
    boxes ``lo``, ``hi``, ``elo``, ``ehi``, which are updated as particles move). Changes
    ``qe`` and ``v`` in place. Returns the impulses: (K, 3) int64 (kind, particle, other) and
    (K, 3) float64 (nx, ny, time), in the order they were applied.

    The pairs a response may have brought within reach are found through cell grids of
    the boxes (``_cell_grid``), filled at the first response: the same pairs as a test of
    every box, found in another order, which the heap's order makes irrelevant."""
    n, ne, nh = qs.shape[0], edges.shape[0], hp_points.shape[0]
    W = max(n, ne, nh, 1)
    initial = _initial_keys(qs, qe, radii, edges, edge_radii, hp_points, hp_normals, pp, pe, W)
    heap = initial.copy()  # sorted: already a heap
    size = len(heap)
    pushed = {np.int64(0): True}  # keys queued after the start (a dict as a set)
    pushed.clear()
    unit, off = _unit_normals(hp_points, hp_normals)
    cnt_e, of_p = _edges_at(edges, n)
    polys = np.zeros((4, 8))
    lens = np.zeros(4, np.int64)
    moved = np.empty(3, np.int64)
    t0, t1 = np.empty((1, 2)), np.empty((1, 2))
    ints = np.empty((16, 3), np.int64)
    flts = np.empty((16, 3))
    nout = 0
    news = np.empty(16, np.int64)
    cand = np.empty(64, np.int64)
    r = np.empty(4, np.int64)
    pstamp, estamp = np.zeros(n, np.int64), np.zeros(ne, np.int64)
    mark = 0
    # the grids: empty until the first response (most steps of a gas have none)
    built = False
    ox, oy, cs, gx, gy = 0.0, 0.0, 1.0, 1, 1
    phead, pnxt, pobj, pmeta, preg, pinbig, pbigs = _cell_grid(lo[:0], hi[:0], ox, oy, cs,
                                                               gx, gy)
    ehead, enxt, eobj, emeta, ereg, einbig, ebigs = _cell_grid(elo[:0], ehi[:0], ox, oy, cs,
                                                               gx, gy)
    while size > 0:
        ev = _heap_pop(heap, size)
        size -= 1
        o = ev % W
        rest = ev // W
        kind = rest % 3
        i = rest // 3
        t, nx, ny = _detect(qs, qe, radii, edges, edge_radii, hp_points, hp_normals, kind, i,
                            o, polys, lens)
        if not t <= 1.0:
            continue
        ints = _grow(ints, nout)
        flts = _grow(flts, nout)
        ints[nout, 0], ints[nout, 1], ints[nout, 2] = kind, i, o
        flts[nout, 0], flts[nout, 1], flts[nout, 2] = nx, ny, t
        nout += 1
        nm = _respond(qs, qe, qe, v, edges, fixed, M, kind, i, o, t, nx, ny, dt, cfactor,
                      moved)
        # moved particles sweep new boxes: visit the new pairs still ahead of us
        for k in range(nm):
            p = moved[k]
            _particle_swept(qs, qe, radii, p, lo, hi, t0, t1)
            for q in range(cnt_e[p], cnt_e[p + 1]):
                _edge_swept(qs, qe, edges, edge_radii, of_p[q], elo, ehi, t0, t1)
        if nm and not built:
            built = True
            ox, oy, cs, gx, gy = _grid_params(lo, hi, elo, ehi)
            # cells 4x coarser than the broad phase's: few queries a step, so filling the
            # grid costs more than a query's extra candidates
            cs *= 4.0
            gx, gy = int((gx - 1) / 4) + 1, int((gy - 1) / 4) + 1
            phead, pnxt, pobj, pmeta, preg, pinbig, pbigs = _cell_grid(lo, hi, ox, oy, cs,
                                                                       gx, gy)
            ehead, enxt, eobj, emeta, ereg, einbig, ebigs = _cell_grid(elo, ehi, ox, oy, cs,
                                                                       gx, gy)
        else:
            for k in range(nm):
                p = moved[k]
                pnxt, pobj, pbigs = _enter(phead, pnxt, pobj, pmeta, preg, pinbig, pbigs, lo,
                                           hi, p, ox, oy, cs, gx, gy, r)
                for q in range(cnt_e[p], cnt_e[p + 1]):
                    enxt, eobj, ebigs = _enter(ehead, enxt, eobj, emeta, ereg, einbig, ebigs,
                                               elo, ehi, of_p[q], ox, oy, cs, gx, gy, r)
        for k in range(nm):
            p = moved[k]
            m = 0
            mark += 1  # particle pairs of p
            cand, nc = _near(phead, pnxt, pobj, pmeta, pbigs, n, lo, hi, p, ox, oy, cs, gx, gy,
                             r, pstamp, mark, cand)
            for c in range(nc):
                j = cand[c]
                if j == p or not _overlap(lo, hi, j, lo, hi, p):
                    continue
                if _pp_may_touch(qs, qe, radii, p, j):
                    news = _grow(news, m)
                    news[m] = (min(p, j) * 3 + PP) * W + max(p, j)
                    m += 1
            mark += 1  # p against edges not its own
            cand, nc = _near(ehead, enxt, eobj, emeta, ebigs, ne, lo, hi, p, ox, oy, cs, gx,
                             gy, r, estamp, mark, cand)
            for c in range(nc):
                e = cand[c]
                if edges[e, 0] == p or edges[e, 1] == p:
                    continue
                if (_overlap(elo, ehi, e, lo, hi, p)
                        and _pe_may_touch(qs, qe, radii, edges, edge_radii, p, e)):
                    news = _grow(news, m)
                    news[m] = (p * 3 + PE) * W + e
                    m += 1
            for q in range(cnt_e[p], cnt_e[p + 1]):  # p's edges against other particles
                e = of_p[q]
                mark += 1
                cand, nc = _near(phead, pnxt, pobj, pmeta, pbigs, n, elo, ehi, e, ox, oy, cs,
                                 gx, gy, r, pstamp, mark, cand)
                for c in range(nc):
                    j = cand[c]
                    if j == edges[e, 0] or j == edges[e, 1]:
                        continue
                    if (_overlap(lo, hi, j, elo, ehi, e)
                            and _pe_may_touch(qs, qe, radii, edges, edge_radii, j, e)):
                        news = _grow(news, m)
                        news[m] = (j * 3 + PE) * W + e
                        m += 1
            for hp in range(nh):
                if _hp_near(qs, qe, radii, unit, off, p, hp):
                    news = _grow(news, m)
                    news[m] = (p * 3 + PH) * W + hp
                    m += 1
            for q in range(m):
                key = news[q]
                if key > ev and not _in_sorted(initial, key) and key not in pushed:
                    pushed[key] = True
                    heap = _heap_push(heap, size, key)
                    size += 1
    return ints[:nout].copy(), flts[:nout].copy()


@_jit
def ccd_detect_all(qs: FloatArray, qe: FloatArray, radii: FloatArray, edges: IntArray,
                   edge_radii: FloatArray, hp_points: FloatArray, hp_normals: FloatArray,
                   pp: IntArray, pe: IntArray) -> tuple[IntArray, FloatArray]:
    """hybrid.detect_all after the broad phase: every contact over qs -> qe, in visiting
    order, as (K, 3) int64 (kind, particle, other) and (K, 3) float64 (t, nx, ny)."""
    n, ne, nh = qs.shape[0], edges.shape[0], hp_points.shape[0]
    W = max(n, ne, nh, 1)
    keys = _initial_keys(qs, qe, radii, edges, edge_radii, hp_points, hp_normals, pp, pe, W)
    polys = np.zeros((4, 8))
    lens = np.zeros(4, np.int64)
    ints = np.empty((16, 3), np.int64)
    flts = np.empty((16, 3))
    m = 0
    for key in keys:
        o = key % W
        rest = key // W
        kind, i = rest % 3, rest // 3
        t, nx, ny = _detect(qs, qe, radii, edges, edge_radii, hp_points, hp_normals, kind, i,
                            o, polys, lens)
        if not t <= 1.0:
            continue
        ints = _grow(ints, m)
        flts = _grow(flts, m)
        ints[m, 0], ints[m, 1], ints[m, 2] = kind, i, o
        flts[m, 0], flts[m, 1], flts[m, 2] = t, nx, ny
        m += 1
    return ints[:m].copy(), flts[:m].copy()


@_jit
def ccd_respond_all(qs: FloatArray, q_pass: FloatArray, qe: FloatArray, v: FloatArray,
                    edges: IntArray, fixed: NDArray[np.bool_], M: FloatArray, ints: IntArray,
                    flts: FloatArray, dt: float, cfactor: float) -> None:
    """One simultaneous pass of hybrid impulses: every contact's impulse from the pass's
    displacements (q_pass - qs)/dt, added to ``v`` and dt times to ``qe`` in visiting order."""
    moved = np.empty(3, np.int64)
    for k in range(ints.shape[0]):
        _respond(qs, q_pass, qe, v, edges, fixed, M, ints[k, 0], ints[k, 1], ints[k, 2],
                 flts[k, 0], flts[k, 1], flts[k, 2], dt, cfactor, moved)


# --------------------------------------------------------------------------- penalty force
@_jit
def penalty_gradient(X: FloatArray, radii: FloatArray, edges: IntArray, edge_radii: FloatArray,
                     hp_points: FloatArray, hp_normals: FloatArray, pp: IntArray, pe: IntArray,
                     k: float, h: float, grad: FloatArray) -> None:
    """PenaltyForce.add_gradient after the broad phase (``pp``, ``pe`` of the boxes grown by
    h / 2): +grad U of every pair closer than r1 + r2 + h (and farther than 1e-10) into
    ``grad`` ((N, 2), in place), contact by contact in visiting order."""
    n, nh = X.shape[0], hp_points.shape[0]
    a, b = 0, 0
    for i in range(n):
        ri = radii[i]
        while a < len(pp) and pp[a, 0] == i:
            j = pp[a, 1]
            a += 1
            nx, ny = X[j, 0] - X[i, 0], X[j, 1] - X[i, 1]
            d = math.sqrt(_dot(nx, ny, nx, ny))
            if not (d < ri + radii[j] + h) or not d >= _MIN_LENGTH:
                continue
            s = k * (d - ri - radii[j] - h) / d
            gx, gy = s * nx, s * ny
            grad[i, 0] += -gx
            grad[i, 1] += -gy
            grad[j, 0] += gx
            grad[j, 1] += gy
        while b < len(pe) and pe[b, 0] == i:
            e = pe[b, 1]
            b += 1
            e0, e1 = edges[e, 0], edges[e, 1]
            abx, aby = X[e1, 0] - X[e0, 0], X[e1, 1] - X[e0, 1]
            al = _dot(X[i, 0] - X[e0, 0], X[i, 1] - X[e0, 1], abx, aby) / _dot(abx, aby, abx, aby)
            al = np.fmin(1.0, np.fmax(0.0, al))
            nx = X[e0, 0] + al * abx - X[i, 0]
            ny = X[e0, 1] + al * aby - X[i, 1]
            d = math.sqrt(_dot(nx, ny, nx, ny))
            if not (d < ri + edge_radii[e] + h) or not d >= _MIN_LENGTH:
                continue
            s = k * (d - ri - edge_radii[e] - h) / d
            gx, gy = s * nx, s * ny
            grad[i, 0] += -gx
            grad[i, 1] += -gy
            grad[e0, 0] += (1.0 - al) * gx
            grad[e0, 1] += (1.0 - al) * gy
            grad[e1, 0] += al * gx
            grad[e1, 1] += al * gy
        for q in range(nh):
            hx, hy = hp_normals[q, 0], hp_normals[q, 1]
            sc = _dot(hp_points[q, 0] - X[i, 0], hp_points[q, 1] - X[i, 1], hx, hy)
            sc = sc / _dot(hx, hy, hx, hy)
            nx, ny = sc * hx, sc * hy
            d = math.sqrt(_dot(nx, ny, nx, ny))
            if not (d < ri + h) or not d >= _MIN_LENGTH:
                continue
            s = k * (d - ri - 0.0 - h) / d
            grad[i, 0] += -(s * nx)
            grad[i, 1] += -(s * ny)


# --------------------------------------------------------------------------- warm-up
def warm(parallel: bool = True) -> None:
    """Compile (or load from the disk cache) every kernel here, on a tiny scene with an edge
    and a halfplane (``parallel`` is accepted for the kernels' common interface: these
    kernels are serial)."""
    qs = np.array([[0.0, 0.0], [0.05, 0.0], [-1.0, 0.1], [1.0, 0.1]])
    qe = qs + np.array([[0.01, 0.0], [-0.01, 0.0], [0.0, -0.2], [0.0, -0.2]])
    v = (qe - qs) / 1e-2
    radii = np.full(4, 0.03)
    edges = np.array([[2, 3]], np.int64)
    er = np.array([0.01])
    hpp, hpn = np.array([[0.0, -1.0]]), np.array([[0.0, 1.0]])
    fixed = np.zeros(4, np.bool_)
    M = np.ones(4)
    lo, hi, elo, ehi = swept_boxes(qs, qe, radii, edges, er)
    pp, pe = grid_pairs(lo, hi, elo, ehi, edges)
    ints, flts = ccd_detect_all(qs, qe, radii, edges, er, hpp, hpn, pp, pe)
    ccd_respond_all(qs, qe.copy(), qe.copy(), v.copy(), edges, fixed, M, ints, flts, 1e-2, 1.0)
    ccd_sequential(qs, qe.copy(), v.copy(), radii, edges, er, hpp, hpn, fixed, M, lo, hi, elo,
                   ehi, pp, pe, 1e-2, 1.0)
    boxes_at(qs, radii, edges, er, 0.05)
    penalty_gradient(qs, radii, edges, er, hpp, hpn, pp, pe, 10.0, 0.1, np.zeros((4, 2)))
