"""The penalty force (spec, "Penalty force"): springs that push overlapping pairs apart.

For every pair closer than r_1 + r_2 + h (h the thickness) the energy is
U = k/2 (|n| - r_1 - r_2 - h)^2, n the vector from the particle to the other
particle, the edge's closest point or the halfplane; pairs with |n| < 1e-10
are skipped (no direction). On an edge the force is shared by its ends with
weights (1 - alpha) and alpha. The pairs come from the broad phase named by
the scene, so a penalty scene of thousands of particles costs O(N) a step.
No Hessian: penalty scenes run with explicit and symplectic Euler.

With the compiled kernels and no collision hooks, the gradient is one compiled pass over
the broad phase's pairs (``penalty_gradient``: the same tests, the same sums in the same
order as below); ``FOSSSIM_KERNELS=numpy`` keeps this module's path.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np

from fosssim.collisions.ccd import compiled_kernels, kernel_arrays
from fosssim.collisions.narrowphase import Contacts, Shapes, overlaps
from fosssim.forces.base import FloatArray, Force
from fosssim.impulse import PE, PP

if TYPE_CHECKING:
    from fosssim.system import System

__all__ = ["PenaltyForce"]

_MIN_LENGTH = 1e-10


class PenaltyForce(Force):
    """Penalty springs on every overlapping pair; ``k`` stiffness, ``thickness`` h."""

    xml_name: ClassVar[str] = "penalty"
    order: ClassVar[int] = 6
    has_hess_x: ClassVar[bool] = False

    def __init__(self, system: System, k: float, thickness: float):
        super().__init__([], system)
        self.count = 1
        self.k = k
        self.h = thickness
        self.shapes = Shapes(system)

    def _contacts(self, x: FloatArray) -> tuple[Contacts, FloatArray]:
        """Contacts with a direction, and their overlap |n| - r_1 - r_2 - h (< 0)."""
        s = self.shapes
        c = overlaps(s, x.reshape(-1, 2), self.h)
        keep = c.dist >= _MIN_LENGTH
        c = Contacts(c.kind[keep], c.i[keep], c.other[keep], c.n[keep], c.dist[keep],
                     c.alpha[keep])
        r_other = np.zeros(len(c))
        pp, pe = c.kind == PP, c.kind == PE
        r_other[pp] = s.radii[c.other[pp]]
        r_other[pe] = s.edge_radii[c.other[pe]]
        return c, c.dist - s.radii[c.i] - r_other - self.h

    def energy(self, x: FloatArray, v: FloatArray) -> float:
        _, gap = self._contacts(x)
        return float(0.5 * self.k * np.sum(gap * gap))

    def _add_gradient_compiled(self, x: FloatArray, grad: FloatArray) -> bool:
        """:meth:`add_gradient` through the compiled kernels; False (nothing done) where
        they are off, the scene has collision hooks, or ``grad`` is not a contiguous
        (2N,) float64 array to add into in place."""
        kern = compiled_kernels(self.shapes)
        if kern is None or not (grad.flags.c_contiguous and grad.dtype == np.float64):
            return False
        radii, edges, er, hpp, hpn = kernel_arrays(self.shapes)
        X = np.ascontiguousarray(x, np.float64).reshape(-1, 2)
        boxes = kern.boxes_at(X, radii, edges, er, 0.5 * self.h)
        c = self.shapes.detect(*boxes, edges)
        kern.penalty_gradient(X, radii, edges, er, hpp, hpn,
                              np.ascontiguousarray(c.pp, np.int64),
                              np.ascontiguousarray(c.pe, np.int64), float(self.k),
                              float(self.h), grad.reshape(-1, 2))
        return True

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        if self._add_gradient_compiled(x, grad):
            return
        c, gap = self._contacts(x)
        if len(c) == 0:
            return
        g = (self.k * gap / c.dist)[:, None] * c.n  # +grad U on the obstacle's side
        hooks = self.shapes.hooks
        if hooks is not None and hooks.penalty:  # a user's per-pair gradient (hooks.py)
            hooks.add_penalty_gradient(self.shapes, c, x.reshape(-1, 2), self.k, self.h,
                                       grad, g)
            return
        # The particle gets -g, the other particle +g, an edge's ends (1 - alpha) g and
        # alpha g; added in visiting order, as the original's loop adds them.
        pp, pe = np.flatnonzero(c.kind == PP), np.flatnonzero(c.kind == PE)
        ends = self.shapes.edges[c.other[pe]]
        a = c.alpha[pe][:, None]
        event = np.concatenate([np.arange(len(c)), pp, pe, pe])
        who = np.concatenate([c.i, c.other[pp], ends[:, 0], ends[:, 1]])
        add = np.concatenate([-g, g[pp], (1.0 - a) * g[pe], a * g[pe]])
        order = np.argsort(event, kind="stable")
        np.add.at(grad.reshape(-1, 2), who[order], add[order])
