"""Simple collisions (spec, "Simple collisions"): impulses on overlapping, approaching pairs.

After the integrator's step, positions are left alone; only velocities change.
Overlaps depend on positions only, so they are found once, vectorized
(:func:`~fosssim.collisions.narrowphase.overlaps`). Approach depends on
velocities that earlier responses of the same step have changed, so the
overlapping pairs are then walked one by one in the spec's visiting order,
each re-tested with the current velocities and answered at once.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fosssim.collisions.geometry import dot
from fosssim.collisions.narrowphase import ImpulseHandler, overlaps
from fosssim.impulse import PE, PP, Impulse

__all__ = ["SimpleCollisions"]

FloatArray = NDArray[np.float64]


class SimpleCollisions(ImpulseHandler):
    """The ``simple`` handler: ``handle`` changes ``v_new`` in place, returns the impulses."""

    def handle(self, x_old: FloatArray, v_old: FloatArray, x_new: FloatArray,
               v_new: FloatArray, dt: float) -> list[Impulse]:
        s = self.shapes
        X = x_new.reshape(-1, 2)
        V = v_new.reshape(-1, 2)  # a view: responses write through to v_new
        contacts = overlaps(s, X, unit_halfplane_normals=True)
        out: list[Impulse] = []
        M = s.M
        for k in range(len(contacts)):
            kind, i, o = int(contacts.kind[k]), int(contacts.i[k]), int(contacts.other[k])
            n = contacts.n[k:k + 1]
            nhat = n / contacts.dist[k] if contacts.dist[k] > 0 else n  # n = 0 never approaches
            if kind == PP:
                if not dot(V[i] - V[o], n[0]) > 0:
                    continue
                d1, d2 = s.responses.particle_particle(M[i:i + 1], M[o:o + 1], V[i:i + 1],
                                                    V[o:o + 1], nhat, self.cfactor)
                V[i] += d1[0]
                V[o] += d2[0]
            elif kind == PE:
                a, b = s.edges[o]
                alpha = contacts.alpha[k:k + 1]
                ve = V[a] + alpha[0] * (V[b] - V[a])
                if not dot(V[i] - ve, n[0]) > 0:
                    continue
                d1, d2, d3 = s.responses.particle_edge(M[i:i + 1], M[a:a + 1], M[b:b + 1],
                                                    V[i:i + 1], V[a:a + 1], V[b:b + 1],
                                                    alpha, nhat, self.cfactor)
                V[i] += d1[0]
                V[a] += d2[0]
                V[b] += d3[0]
            else:
                if not dot(V[i], n[0]) > 0:
                    continue
                V[i] += s.responses.particle_halfplane(M[i:i + 1], V[i:i + 1], nhat,
                                                    self.cfactor)[0]
            out.append(Impulse(kind, i, o, (float(n[0, 0]), float(n[0, 1])), 0.0))
        return out
