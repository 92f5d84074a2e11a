"""Continuous-time collision detection and response (spec, "Continuous-time").

Over a step every particle moves on a straight line, q(t) = q_s + t (q_e - q_s),
t in [0, 1]. A pair collides at the first t where it both overlaps and
approaches; both conditions are polynomial inequalities in t:

- particle-particle: overlap (r1 + r2)^2 - |x2 - x1|^2 > 0 (quadratic),
  approach -(d/dt)|x2 - x1|^2 / 2 > 0 (linear);
- particle-halfplane: the same with the distance along the normal;
- particle-edge: with alpha = A/G the unclamped closest-point parameter
  (A = (x1 - x2).(x3 - x2), G = |x3 - x2|^2, quadratics), overlap
  A^2 - G |x2 - x1|^2 + (r1 + r2)^2 G > 0 (quartic), inside the edge A > 0 and
  (x1 - x3).(x2 - x3) > 0 (quadratics), approach (v1 - v_edge).n > 0 with the
  denominators cleared: (G u - A w).(G e21 + A e32) > 0 (quintic), where
  u = dx1 - dx2, w = dx3 - dx2, e21 = x2 - x1, e32 = x3 - x2 along the motion.

The first time is found by :func:`fosssim.collisions.polynomial.first_time`.
The response is the Theme 2 impulse computed from the step's displacement
velocities (q_e - q_s)/dt, applied to the velocity and (times dt) to the
end-of-step position.

:class:`ContinuousTimeCollisions` answers pairs one at a time in the visiting
order, each seeing the positions earlier responses left; a vectorized swept-box
broad phase picks the pairs to visit, and whenever a response moves particles
their new sweeps are tested again against everything still to be visited.

With the compiled kernels (``fosssim.kernels.collisions_numba``) and no collision hooks,
everything after the broad phase runs as one compiled loop doing the same operations in the
same order; ``FOSSSIM_KERNELS=numpy`` keeps this module's path.
"""

from __future__ import annotations

import heapq
import math
from types import ModuleType

import numpy as np
from numpy.typing import NDArray

from fosssim.collisions.broadphase import overlap
from fosssim.collisions.geometry import (dot, edge_boxes, norm, particle_boxes,
                                         segment_closest, swept_boxes)
from fosssim.collisions.narrowphase import ImpulseHandler, Shapes
from fosssim.collisions.polynomial import first_time
from fosssim.impulse import PE, PH, PP, Impulse

__all__ = ["pp_polynomials", "pe_polynomials", "ph_polynomials", "detect", "Hit", "StepMotion",
           "ContinuousTimeCollisions", "swept_pairs", "apply_response", "compiled_kernels",
           "compiled_candidates", "kernel_arrays"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Vec = tuple[float, float]
Poly = list[float]
Hit = tuple[float, Vec]  # (time in [0, 1], normal n not normalized)


def _dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1]


def _sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1])


def _at(x: Vec, dx: Vec, t: float) -> Vec:
    return (x[0] + t * dx[0], x[1] + t * dx[1])


def _mul(p: Poly, q: Poly) -> Poly:
    """Product of polynomials (highest coefficient first)."""
    out = [0.0] * (len(p) + len(q) - 1)
    for a, pa in enumerate(p):
        for b, qb in enumerate(q):
            out[a + b] += pa * qb
    return out


def _add(*ps: Poly) -> Poly:
    n = max(len(p) for p in ps)
    out = [0.0] * n
    for p in ps:
        for k, c in enumerate(p):
            out[n - len(p) + k] += c
    return out


def _scale(s: float, p: Poly) -> Poly:
    return [s * c for c in p]


def pp_polynomials(x1: Vec, x2: Vec, dx1: Vec, dx2: Vec, r: float) -> list[Poly]:
    """Overlap (quadratic) and approach (linear) of two particles; r = r1 + r2."""
    d = _sub(x2, x1)
    u = _sub(dx2, dx1)
    uu = _dot(u, u)
    return [[-uu, -2.0 * _dot(u, d), r * r - _dot(d, d)],
            [-uu, -_dot(u, d)]]


def ph_polynomials(x1: Vec, dx1: Vec, p: Vec, n: Vec, r: float) -> list[Poly]:
    """Overlap (quadratic) and approach (linear) of a particle and a halfplane."""
    s = _dot(_sub(p, x1), n)
    w = _dot(dx1, n)
    return [[-w * w, 2.0 * s * w, r * r * _dot(n, n) - s * s],
            [-w * w, s * w]]


def pe_polynomials(x1: Vec, x2: Vec, x3: Vec, dx1: Vec, dx2: Vec, dx3: Vec,
                   r: float) -> list[Poly]:
    """Overlap (quartic), within the edge (two quadratics), approach (quintic); r = r1 + r_e."""
    s0, w = _sub(x3, x2), _sub(dx3, dx2)  # e32 = s0 + t w
    p0, q = _sub(x2, x1), _sub(dx2, dx1)  # e21 = p0 + t q
    u = (-q[0], -q[1])  # dx1 - dx2
    A = [_dot(u, w), -_dot(p0, w) + _dot(u, s0), -_dot(p0, s0)]  # (x1 - x2).e32
    G = [_dot(w, w), 2.0 * _dot(s0, w), _dot(s0, s0)]
    D = [_dot(q, q), 2.0 * _dot(q, p0), _dot(p0, p0)]  # |x2 - x1|^2
    overlap = _add(_mul(A, A), _scale(-1.0, _mul(D, G)), _scale(r * r, G))
    p1, q1 = _sub(x1, x3), _sub(dx1, dx3)
    p2, q2 = _sub(x2, x3), _sub(dx2, dx3)
    left = [_dot(q1, q2), _dot(q1, p2) + _dot(p1, q2), _dot(p1, p2)]
    # (G u - A w).(G e21 + A e32) = G^2 u.e21 + G A (u.e32 - w.e21) - A^2 w.e32
    u_e21 = [_dot(u, q), _dot(u, p0)]
    u_e32 = [_dot(u, w), _dot(u, s0)]
    w_e21 = [_dot(w, q), _dot(w, p0)]
    w_e32 = [_dot(w, w), _dot(w, s0)]
    GA = _mul(G, A)
    approach = _add(_mul(_mul(G, G), u_e21),
                    _mul(GA, _add(u_e32, _scale(-1.0, w_e21))),
                    _scale(-1.0, _mul(_mul(A, A), w_e32)))
    return [overlap, A, left, approach]


class StepMotion:
    """Start positions, current end positions and velocities as (N, 2) views."""

    def __init__(self, qs: FloatArray, qe: FloatArray, v: FloatArray):
        self.qs = qs.reshape(-1, 2)
        self.qe = qe.reshape(-1, 2)
        self.v = v.reshape(-1, 2)

    def motion(self, i: int) -> tuple[Vec, Vec]:
        s, e = self.qs[i], self.qe[i]
        return (float(s[0]), float(s[1])), (float(e[0] - s[0]), float(e[1] - s[1]))


def detect(shapes: Shapes, st: StepMotion, kind: int, i: int, o: int) -> Hit | None:
    """First contact (time, normal) of one pair over the step, or None."""
    x1, d1 = st.motion(i)
    if kind == PP:
        x2, d2 = st.motion(o)
        r = float(shapes.radii[i] + shapes.radii[o])
        polys = shapes.hooks.pp_polynomials if shapes.hooks is not None else pp_polynomials
        t = first_time(polys(x1, x2, d1, d2, r))
        if not t <= 1.0:
            return None
        return t, _sub(_at(x2, d2, t), _at(x1, d1, t))
    if kind == PE:
        a, b = (int(k) for k in shapes.edges[o])
        x2, d2 = st.motion(a)
        x3, d3 = st.motion(b)
        r = float(shapes.radii[i] + shapes.edge_radii[o])
        polys = shapes.hooks.pe_polynomials if shapes.hooks is not None else pe_polynomials
        t = first_time(polys(x1, x2, x3, d1, d2, d3, r))
        if not t <= 1.0:
            return None
        p1, p2, p3 = _at(x1, d1, t), _at(x2, d2, t), _at(x3, d3, t)
        e = _sub(p3, p2)
        alpha = _dot(_sub(p1, p2), e) / _dot(e, e)
        n = (p2[0] + alpha * e[0] - p1[0], p2[1] + alpha * e[1] - p1[1])
        if n[0] == 0.0 and n[1] == 0.0:
            return None
        return t, n
    p = (float(shapes.hp_points[o, 0]), float(shapes.hp_points[o, 1]))
    nh = (float(shapes.hp_normals[o, 0]), float(shapes.hp_normals[o, 1]))
    polys = shapes.hooks.ph_polynomials if shapes.hooks is not None else ph_polynomials
    t = first_time(polys(x1, d1, p, nh, float(shapes.radii[i])))
    if not t <= 1.0:
        return None
    s = _dot(_sub(_sub(p, x1), (t * d1[0], t * d1[1])), nh) / _dot(nh, nh)
    return t, (s * nh[0], s * nh[1])


def apply_response(shapes: Shapes, qs: FloatArray, qe: FloatArray, qe_out: FloatArray,
                   v_out: FloatArray, kind: int, i: int, o: int, hit: Hit, dt: float,
                   cfactor: float) -> list[int]:
    """Answer one contact: impulses from (qe - qs)/dt, added to ``v_out`` and dt times to
    ``qe_out`` (all (N, 2)). Returns the particles whose state changed."""
    t, n = hit
    nhat = np.array([n], dtype=np.float64)
    nhat /= math.sqrt(n[0] * n[0] + n[1] * n[1])
    M = shapes.M
    if kind == PP:
        who = [i, o]
        u = (qe[who] - qs[who]) / dt
        dv = shapes.responses.particle_particle(M[i:i + 1], M[o:o + 1], u[0:1], u[1:2],
                                                nhat, cfactor)
    elif kind == PE:
        a, b = (int(k) for k in shapes.edges[o])
        who = [i, a, b]
        u = (qe[who] - qs[who]) / dt
        x = qs[who] + t * dt * u  # positions at the time of contact
        e = x[2] - x[1]
        alpha = min(1.0, max(0.0, float(np.dot(x[0] - x[1], e) / np.dot(e, e))))
        dv = shapes.responses.particle_edge(M[i:i + 1], M[a:a + 1], M[b:b + 1], u[0:1],
                                            u[1:2], u[2:3], np.array([alpha]), nhat, cfactor)
    else:
        who = [i]
        u = (qe[who] - qs[who]) / dt
        dv = (shapes.responses.particle_halfplane(M[i:i + 1], u, nhat, cfactor),)
    moved = []
    for k, d in zip(who, dv):
        if not shapes.fixed[k]:
            v_out[k] += d[0]
            qe_out[k] += dt * d[0]
            moved.append(k)
    return moved


def _swept_boxes(shapes: Shapes, qs: FloatArray, qe: FloatArray
                 ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Boxes swept over the step by particles (lo, hi) and edges (elo, ehi)."""
    lo, hi = swept_boxes(*particle_boxes(qs, shapes.radii), *particle_boxes(qe, shapes.radii))
    elo, ehi = swept_boxes(*edge_boxes(qs, shapes.edges, shapes.edge_radii),
                           *edge_boxes(qe, shapes.edges, shapes.edge_radii))
    return lo, hi, elo, ehi


# Pairs whose distance provably stays above the sum of radii (with this margin)
# over the whole step are not handed to the root finder.
_MARGIN_REL, _MARGIN_ABS = 1e-7, 1e-12
_SAMPLES = 8


def _pp_may_touch(shapes: Shapes, qs: FloatArray, qe: FloatArray, i: IntArray,
                  j: IntArray) -> NDArray[np.bool_]:
    """False where two particles' closest approach over the step exceeds r1 + r2."""
    d0 = qs[j] - qs[i]
    u = (qe[j] - qs[j]) - (qe[i] - qs[i])
    uu = dot(u, u)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(uu > 0, np.clip(-dot(d0, u) / uu, 0.0, 1.0), 0.0)
    dmin = norm(d0 + t[:, None] * u)
    r = shapes.radii[i] + shapes.radii[j]
    return dmin < r * (1 + _MARGIN_REL) + _MARGIN_ABS * (1 + norm(d0))


def _pe_may_touch(shapes: Shapes, qs: FloatArray, qe: FloatArray, i: IntArray,
                  e: IntArray) -> NDArray[np.bool_]:
    """False where a particle provably stays farther than r1 + r_e from an edge.

    The distance to a moving segment changes at most at speed
    S = |dx1| + max(|dx2|, |dx3|); sampled at 9 times, it is bounded below on
    each eighth of the step by (d_k + d_k+1 - S/8) / 2.
    """
    a, b = shapes.edges[e, 0], shapes.edges[e, 1]
    dq = qe - qs
    speed = norm(dq[i]) + np.maximum(norm(dq[a]), norm(dq[b]))
    if len(i) == 0:
        return np.zeros(0, dtype=bool)
    r = shapes.radii[i] + shapes.edge_radii[e]
    prev = None
    lower = np.full(len(i), np.inf)
    s1, s2, s3, d1, d2, d3 = qs[i], qs[a], qs[b], dq[i], dq[a], dq[b]
    for k in range(_SAMPLES + 1):
        t = k / _SAMPLES
        x1 = s1 + t * d1
        _, closest = segment_closest(x1, s2 + t * d2, s3 + t * d3)
        d = norm(closest - x1)
        if prev is not None:
            lower = np.minimum(lower, 0.5 * (prev + d - speed / _SAMPLES))
        prev = d
    scale = 1 + norm(qs[i]) + speed
    return ~(lower >= r * (1 + _MARGIN_REL) + _MARGIN_ABS * scale)


def swept_pairs(shapes: Shapes, qs: FloatArray, qe: FloatArray) -> list[tuple[int, int, int]]:
    """(particle, kind, other) of every pair that may touch over the step, in visiting order."""
    lo, hi, elo, ehi = _swept_boxes(shapes, qs, qe)
    c = shapes.detect(lo, hi, elo, ehi, shapes.edges)
    pp = c.pp[_pp_may_touch(shapes, qs, qe, c.pp[:, 0], c.pp[:, 1])]
    pe = c.pe[_pe_may_touch(shapes, qs, qe, c.pe[:, 0], c.pe[:, 1])]
    pairs = [(i, PP, j) for i, j in pp.tolist()]
    pairs += [(i, PE, e) for i, e in pe.tolist()]
    pairs += _halfplane_pairs(shapes, qs, qe, np.arange(shapes.n))
    pairs.sort()
    return pairs


def _halfplane_pairs(shapes: Shapes, qs: FloatArray, qe: FloatArray,
                     who: IntArray) -> list[tuple[int, int, int]]:
    """(particle, PH, halfplane) for particles ``who`` that come near a halfplane's line."""
    if len(shapes.hp_points) == 0 or len(who) == 0:
        return []
    nrm = shapes.hp_normals / norm(shapes.hp_normals)[:, None]
    off = shapes.hp_points[:, 0] * nrm[:, 0] + shapes.hp_points[:, 1] * nrm[:, 1]
    ds = qs[who] @ nrm.T - off  # signed distances at the start and end of the step
    de = qe[who] @ nrm.T - off
    r = (shapes.radii[who][:, None] * (1 + _MARGIN_REL)
         + _MARGIN_ABS * (1 + np.abs(ds) + np.abs(de)))
    near = (np.minimum(ds, de) < r) & (np.maximum(ds, de) > -r)
    return [(int(who[a]), PH, int(h)) for a, h in zip(*np.nonzero(near))]


class _Sweeps:
    """Swept boxes of particles and edges, kept up to date as responses move particles."""

    def __init__(self, shapes: Shapes, qs: FloatArray, qe: FloatArray):
        self.s, self.qs, self.qe = shapes, qs, qe
        self.lo, self.hi, self.elo, self.ehi = _swept_boxes(shapes, qs, qe)
        self.ends = np.arange(shapes.n)

    def _edges_of(self, p: int) -> IntArray:
        e = self.s.edges
        return np.flatnonzero((e[:, 0] == p) | (e[:, 1] == p))

    def moved(self, p: int) -> None:
        """Recompute the boxes of particle ``p`` and of its edges."""
        s, qs, qe = self.s, self.qs, self.qe
        k = np.array([p])
        self.lo[k], self.hi[k] = swept_boxes(*particle_boxes(qs[k], s.radii[k]),
                                             *particle_boxes(qe[k], s.radii[k]))
        e = self._edges_of(p)
        if len(e):
            self.elo[e], self.ehi[e] = swept_boxes(
                *edge_boxes(qs, s.edges[e], s.edge_radii[e]),
                *edge_boxes(qe, s.edges[e], s.edge_radii[e]))

    def pairs_touching(self, p: int) -> list[tuple[int, int, int]]:
        """Every pair involving particle ``p`` (as particle or edge end) that may touch."""
        s, qs, qe = self.s, self.qs, self.qe
        lo, hi, elo, ehi = self.lo, self.hi, self.elo, self.ehi
        out: list[tuple[int, int, int]] = []
        j = np.flatnonzero(overlap(lo, hi, lo[p], hi[p]))
        j = j[j != p]
        j = j[_pp_may_touch(s, qs, qe, np.full(len(j), p), j)]
        out.extend((min(p, k), PP, max(p, k)) for k in j.tolist())
        e = np.flatnonzero(overlap(elo, ehi, lo[p], hi[p]) & (s.edges[:, 0] != p)
                           & (s.edges[:, 1] != p))
        e = e[_pe_may_touch(s, qs, qe, np.full(len(e), p), e)]
        out.extend((p, PE, k) for k in e.tolist())
        for k in self._edges_of(p).tolist():
            j = np.flatnonzero(overlap(lo, hi, elo[k], ehi[k]) & (self.ends != s.edges[k, 0])
                               & (self.ends != s.edges[k, 1]))
            j = j[_pe_may_touch(s, qs, qe, j, np.full(len(j), k))]
            out.extend((q, PE, k) for q in j.tolist())
        out.extend(_halfplane_pairs(s, qs, qe, np.array([p])))
        return out


def compiled_kernels(shapes: Shapes) -> ModuleType | None:
    """The compiled collision kernels for ``shapes``, or None: without numba, with
    ``FOSSSIM_KERNELS=numpy``, or when the scene's catalogue has collision hooks (a user's
    Python function must answer its pairs, so the whole handler stays on this module's path)."""
    if shapes.hooks is not None:
        return None
    from fosssim.kernels import compiled_collisions
    return compiled_collisions()


def kernel_arrays(shapes: Shapes) -> tuple[FloatArray, IntArray, FloatArray, FloatArray,
                                           FloatArray]:
    """(radii (N,), edges (E, 2), edge radii (E,), halfplane points and normals (H, 2)) as
    the contiguous float64/int64 arrays the compiled kernels take."""
    return (np.ascontiguousarray(shapes.radii, np.float64),
            np.ascontiguousarray(shapes.edges, np.int64).reshape(-1, 2),
            np.ascontiguousarray(shapes.edge_radii, np.float64),
            np.ascontiguousarray(shapes.hp_points, np.float64).reshape(-1, 2),
            np.ascontiguousarray(shapes.hp_normals, np.float64).reshape(-1, 2))


def compiled_candidates(kern: ModuleType, shapes: Shapes, qs: FloatArray, qe: FloatArray
                        ) -> tuple[tuple[FloatArray, ...], IntArray, IntArray]:
    """The swept boxes (lo, hi, elo, ehi) and the broad phase's pairs (pp, pe) of the motion
    qs -> qe ((N, 2)), through the compiled kernels and the scene's broad phase."""
    radii, edges, er, _, _ = kernel_arrays(shapes)
    boxes = kern.swept_boxes(qs, qe, radii, edges, er)
    c = shapes.detect(*boxes, edges)
    return boxes, np.ascontiguousarray(c.pp, np.int64), np.ascontiguousarray(c.pe, np.int64)


def _impulses(ints: IntArray, flts: FloatArray) -> list[Impulse]:
    """Impulse records from the compiled handler's (K, 3) kind/particle/other and
    nx/ny/time rows."""
    return [Impulse(k, i, o, (nx, ny), t)
            for (k, i, o), (nx, ny, t) in zip(ints.tolist(), flts.tolist())]


class ContinuousTimeCollisions(ImpulseHandler):
    """The ``continuous-time`` handler: sequential first-contact impulses, records with times."""

    def handle(self, x_old: FloatArray, v_old: FloatArray, x_new: FloatArray,
               v_new: FloatArray, dt: float) -> list[Impulse]:
        s = self.shapes
        kern = compiled_kernels(s)
        if kern is not None:
            return self._handle_compiled(kern, x_old, x_new, v_new, dt)
        st = StepMotion(x_old, x_new, v_new)
        queue = swept_pairs(s, st.qs, st.qe)  # sorted: already a heap
        queued = set(queue)
        sweeps = _Sweeps(s, st.qs, st.qe)
        out: list[Impulse] = []
        while queue:
            ev = heapq.heappop(queue)
            kind_i, kind, o = ev
            hit = detect(s, st, kind, kind_i, o)
            if hit is None:
                continue
            out.append(Impulse(kind, kind_i, o, hit[1], hit[0]))
            moved = apply_response(s, st.qs, st.qe, st.qe, st.v, kind, kind_i, o, hit, dt,
                                   self.cfactor)
            # moved particles sweep new boxes: visit the new pairs still ahead of us
            for p in moved:
                sweeps.moved(p)
            for p in moved:
                for new in sweeps.pairs_touching(p):
                    if new > ev and new not in queued:
                        queued.add(new)
                        heapq.heappush(queue, new)
        return out

    def _handle_compiled(self, kern: ModuleType, x_old: FloatArray, x_new: FloatArray,
                         v_new: FloatArray, dt: float) -> list[Impulse]:
        """:meth:`handle` through ``kernels.collisions_numba.ccd_sequential`` (same pairs,
        same order, same impulses; ``x_new``/``v_new`` (2N,) changed in place)."""
        s = self.shapes
        qs = np.ascontiguousarray(x_old, np.float64).reshape(-1, 2)
        qe, v = x_new.reshape(-1, 2), v_new.reshape(-1, 2)  # views: write through
        (lo, hi, elo, ehi), pp, pe = compiled_candidates(kern, s, qs, qe)
        radii, edges, er, hpp, hpn = kernel_arrays(s)
        ints, flts = kern.ccd_sequential(qs, qe, v, radii, edges, er, hpp, hpn,
                                         np.ascontiguousarray(s.fixed, np.bool_), s.M,
                                         lo, hi, elo, ehi, pp, pe, float(dt),
                                         float(self.cfactor))
        return _impulses(ints, flts)
