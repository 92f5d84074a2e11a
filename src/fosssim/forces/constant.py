"""A constant force on every particle (spec: "constant")."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from fosssim.forces.base import Instances, FloatArray, Force, Param
from fosssim.registry import register_force

if TYPE_CHECKING:
    from fosssim.system import System


@register_force
class ConstantForce(Force):
    """The same force f on every particle (not mass-scaled): U = -sum_i f . x_i."""

    xml_name = "constantforce"
    order = 3
    has_hess_x = False
    params = (
        Param("fx", doc="force, x component"),
        Param("fy", doc="force, y component"),
    )

    def __init__(self, instances: Instances, system: System):
        super().__init__(instances, system)
        self.f = np.stack([self.column(instances, "fx"), self.column(instances, "fy")], axis=1)
        self.n = system.n

    def energy(self, x: FloatArray, v: FloatArray) -> float:
        X = x.reshape(-1, 2)
        return float(-sum(np.sum(X @ f) for f in self.f))

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        for f in self.f:
            grad -= np.tile(f, self.n)
