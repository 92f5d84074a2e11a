"""A constant force on every particle (spec: "constant"), and the shared uniform-field base."""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from fosssim.forces.base import FloatArray, Force, Instances, Param

if TYPE_CHECKING:
    from fosssim.system import System


class UniformField(Force):
    """The same vector (fx, fy) on every particle, times a per-particle weight.

    U = -sum_i w_i f . x_i, so +grad U on particle i is -w_i f. Each element of the
    scene is one instance acting on all particles.
    """

    has_hess_x = False
    params = (
        Param("fx", doc="x component"),
        Param("fy", doc="y component"),
    )

    def __init__(self, instances: Instances, system: System):
        super().__init__(instances, system)
        self.f = np.stack([self.column(instances, "fx"), self.column(instances, "fy")], axis=1)
        self.w = self.weights(system)  # (2N,): each particle's weight, repeated for x and y
        self.n = system.n

    def weights(self, system: System) -> FloatArray:
        raise NotImplementedError

    def energy(self, x: FloatArray, v: FloatArray) -> float:
        # -sum_i w_i (fx x_i + fy y_i), as two weighted sums of one coordinate each: no
        # (2N,) temporaries, and no BLAS call (a frame's plot reads it; 2 ms at N = 100,000)
        w = self.w[0::2]
        wx, wy = float(np.sum(w * x[0::2])), float(np.sum(w * x[1::2]))
        return float(-sum(fx * wx + fy * wy for fx, fy in self.f))

    @cached_property
    def terms(self) -> list[FloatArray]:
        """Each element's gradient w * (fx, fy, fx, fy, ...), (2N,): the same at every step."""
        return [self.w * np.tile(f, self.n) for f in self.f]

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        for term in self.terms:  # one pass per element, vectorized over particles
            grad -= term


class ConstantForce(UniformField):
    """The same force f on every particle (not mass-scaled): U = -sum_i f . x_i."""

    xml_name = "constantforce"
    order = 3
    params = (Param("fx", doc="force, x component"), Param("fy", doc="force, y component"))

    def weights(self, system: System) -> FloatArray:
        return np.ones(2 * system.n)
