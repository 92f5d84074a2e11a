"""Hybrid collision handling (spec, "Continuous-time and hybrid collisions").

After the step (whose forces include the penalty force with the hybrid's k and
thickness):

1. up to ``maxiters`` passes: detect every continuous-time contact between
   the start positions and the current end positions, then answer all of them
   at once (each impulse computed from the pass's displacements, the changes
   summed in visiting order);
2. if contacts remain, impact zones: the particles of each contact form a
   zone, zones sharing a particle merge, and every zone moves rigidly over
   the step (its centre of mass translating, the zone turning at the angular
   velocity of its displacements; a zone with a fixed particle or touching a
   halfplane stays where it started, at rest); contacts are detected again and
   zones grow until they stop changing.

The original's hybrid handler writes no impulse records.

With the compiled kernels and no collision hooks, each pass's detection and its
impulses run compiled (``ccd_detect_all``, ``ccd_respond_all``: the same pairs, the same
operations in the same order); the impact zones' rigid motion stays here (it is rare).
``FOSSSIM_KERNELS=numpy`` keeps the whole of this module's path.
"""

from __future__ import annotations

import math
from types import ModuleType

import numpy as np
from numpy.typing import NDArray

from fosssim.collisions.ccd import (Hit, StepMotion, apply_response, compiled_candidates,
                                    compiled_kernels, detect, kernel_arrays, swept_pairs)
from fosssim.collisions.narrowphase import ImpulseHandler, Shapes
from fosssim.impulse import PE, PP, Impulse

__all__ = ["HybridCollisions", "Zone", "grow_zones", "rigid_zone_motion"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Contact = tuple[int, int, int, Hit]  # (kind, particle, other, hit)
Zone = tuple[frozenset[int], bool]  # (particles, touches a halfplane)


def detect_all(shapes: Shapes, qs: FloatArray, qe: FloatArray) -> list[Contact]:
    """Every contact over the motion qs -> qe ((N, 2) arrays), in visiting order."""
    st = StepMotion(qs, qe, qe)  # velocities are not read by detection
    out = []
    for i, kind, o in swept_pairs(shapes, qs, qe):
        hit = detect(shapes, st, kind, i, o)
        if hit is not None:
            out.append((kind, i, o, hit))
    return out


def grow_zones(shapes: Shapes, zones: list[Zone], contacts: list[Contact]) -> list[Zone]:
    """``zones`` plus a zone per contact, merged where they share a particle."""
    parts = list(zones)
    for kind, i, o, _ in contacts:
        if kind == PP:
            parts.append((frozenset((i, o)), False))
        elif kind == PE:
            a, b = (int(k) for k in shapes.edges[o])
            parts.append((frozenset((i, a, b)), False))
        else:
            parts.append((frozenset((i,)), True))
    merged: list[Zone] = []
    for verts, hp in parts:
        # fold every existing zone that shares a particle into this one
        keep = []
        for v2, h2 in merged:
            if verts & v2:
                verts, hp = verts | v2, hp or h2
            else:
                keep.append((v2, h2))
        merged = keep + [(verts, hp)]
    return merged


def rigid_zone_motion(shapes: Shapes, qs: FloatArray, zone: Zone, dt: float,
                      qe: FloatArray, v: FloatArray) -> None:
    """Move one zone rigidly from ``qs``; writes its rows of ``qe`` and ``v`` ((N, 2))."""
    verts, halfplane = zone
    idx = np.array(sorted(verts), dtype=np.int64)
    if halfplane or bool(shapes.fixed[idx].any()):
        qe[idx] = qs[idx]
        v[idx] = 0.0
        return
    m = shapes.mass[idx]
    dx = qe[idx] - qs[idx]
    total = m.sum()
    cm = (m[:, None] * qs[idx]).sum(axis=0) / total
    p = (m[:, None] * dx).sum(axis=0) / total  # displacement of the centre of mass
    r = qs[idx] - cm
    rel = dx - p
    L = float(np.sum(m * (r[:, 0] * rel[:, 1] - r[:, 1] * rel[:, 0])))
    inertia = float(np.sum(m * (r[:, 0] ** 2 + r[:, 1] ** 2)))
    w = L / inertia  # the angle turned over the step
    c, s = math.cos(w), math.sin(w)
    rperp = np.stack([-r[:, 1], r[:, 0]], axis=1)
    qe[idx] = cm + p + c * r + s * rperp
    v[idx] = (qe[idx] - qs[idx]) / dt


def _same_zones(a: list[Zone], b: list[Zone]) -> bool:
    return len(a) == len(b) and set(a) == set(b)


class HybridCollisions(ImpulseHandler):
    """The ``hybrid`` handler (the penalty force is added by ``forces_for``)."""

    def _detect_compiled(self, kern: ModuleType, qs: FloatArray, qe: FloatArray
                         ) -> tuple[IntArray, FloatArray]:
        """:func:`detect_all` through the compiled kernels: (K, 3) int64 (kind, particle,
        other) and (K, 3) float64 (t, nx, ny), in visiting order."""
        radii, edges, er, hpp, hpn = kernel_arrays(self.shapes)
        _, pp, pe = compiled_candidates(kern, self.shapes, qs, qe)
        return kern.ccd_detect_all(qs, qe, radii, edges, er, hpp, hpn, pp, pe)

    def _contacts(self, kern: ModuleType | None, qs: FloatArray,
                  qe: FloatArray) -> list[Contact]:
        """Every contact over qs -> qe, compiled when ``kern`` is given."""
        if kern is None:
            return detect_all(self.shapes, qs, qe)
        ints, flts = self._detect_compiled(kern, qs, qe)
        return [(k, i, o, (t, (nx, ny)))
                for (k, i, o), (t, nx, ny) in zip(ints.tolist(), flts.tolist())]

    def _impulse_passes(self, qs: FloatArray, qe: FloatArray, v: FloatArray,
                        dt: float) -> bool:
        """Up to maxiters simultaneous passes, in place; True when no contact is left."""
        contacts = detect_all(self.shapes, qs, qe)
        for _ in range(self.maxiters):
            if not contacts:
                break
            q_pass = qe.copy()
            for kind, i, o, hit in contacts:
                apply_response(self.shapes, qs, q_pass, qe, v, kind, i, o, hit, dt,
                               self.cfactor)
            contacts = detect_all(self.shapes, qs, qe)
        return not contacts

    def _impulse_passes_compiled(self, kern: ModuleType, qs: FloatArray, qe: FloatArray,
                                 v: FloatArray, dt: float) -> bool:
        """:meth:`_impulse_passes` through the compiled kernels (qe, v (N, 2) in place)."""
        s = self.shapes
        _, edges, _, _, _ = kernel_arrays(s)
        fixed = np.ascontiguousarray(s.fixed, np.bool_)
        ints, flts = self._detect_compiled(kern, qs, qe)
        for _ in range(self.maxiters):
            if len(ints) == 0:
                break
            q_pass = qe.copy()
            kern.ccd_respond_all(qs, q_pass, qe, v, edges, fixed, s.M, ints, flts, float(dt),
                                 float(self.cfactor))
            ints, flts = self._detect_compiled(kern, qs, qe)
        return len(ints) == 0

    def _impact_zones(self, qs: FloatArray, qe: FloatArray, v: FloatArray, dt: float,
                      kern: ModuleType | None = None) -> None:
        zones = grow_zones(self.shapes, [], self._contacts(kern, qs, qe))
        while True:
            for zone in zones:
                rigid_zone_motion(self.shapes, qs, zone, dt, qe, v)
            grown = grow_zones(self.shapes, zones, self._contacts(kern, qs, qe))
            if _same_zones(grown, zones):
                return
            zones = grown

    def handle(self, x_old: FloatArray, v_old: FloatArray, x_new: FloatArray,
               v_new: FloatArray, dt: float) -> list[Impulse]:
        qs, qe, v = x_old.reshape(-1, 2), x_new.reshape(-1, 2), v_new.reshape(-1, 2)
        kern = compiled_kernels(self.shapes)
        if kern is not None and qe.flags.c_contiguous and v.flags.c_contiguous:
            qs = np.ascontiguousarray(qs, np.float64)
            if not self._impulse_passes_compiled(kern, qs, qe, v, dt):
                self._impact_zones(qs, qe, v, dt, kern)
            return []
        if not self._impulse_passes(qs, qe, v, dt):
            self._impact_zones(qs, qe, v, dt)
        return []
