"""Uniform gravitational acceleration (spec: "simple gravity")."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from fosssim.forces.base import Instances, FloatArray, Force, Param
from fosssim.registry import register_force

if TYPE_CHECKING:
    from fosssim.system import System


@register_force
class SimpleGravity(Force):
    """Constant acceleration g on every particle: U = -sum_i m_i g . x_i."""

    xml_name = "simplegravity"
    order = 1
    has_hess_x = False
    params = (
        Param("fx", doc="acceleration, x component"),
        Param("fy", doc="acceleration, y component"),
    )

    def __init__(self, instances: Instances, system: System):
        super().__init__(instances, system)
        # One row per instance; each acts on all particles.
        self.g = np.stack([self.column(instances, "fx"), self.column(instances, "fy")], axis=1)
        self.m = system.m

    def energy(self, x: FloatArray, v: FloatArray) -> float:
        X = x.reshape(-1, 2)
        m = self.m[0::2]
        return float(-sum(np.sum(m * (X @ g)) for g in self.g))

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        n = self.m.size // 2
        for g in self.g:  # one pass per <simplegravity> element, vectorized over particles
            grad -= self.m * np.tile(g, n)
