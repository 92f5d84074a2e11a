"""A vortex around particle i acting on particle j (spec: "vortex")."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from fosssim.forces.base import Instances, FloatArray, Force, Param, pair_geometry
from fosssim.sparse import Scatter

if TYPE_CHECKING:
    from fosssim.system import System


class VortexForce(Force):
    """F_j = kvc/l^2 (kbs perp(n) - (v_j - v_i)), F_i = -F_j. No energy, no Hessian."""

    xml_name = "vortexforce"
    order = 5
    has_energy = False
    has_hess_x = False
    params = (
        Param("i", "particle", doc="the vortex's centre particle"),
        Param("j", "particle", doc="the particle it drives"),
        Param("kbs", doc="Biot-Savart constant (swirl strength)"),
        Param("kvc", doc="viscosity constant"),
    )

    def __init__(self, instances: Instances, system: System):
        super().__init__(instances, system)
        self.i = self.column(instances, "i", np.int64)
        self.j = self.column(instances, "j", np.int64)
        self.kbs = self.column(instances, "kbs")
        self.kvc = self.column(instances, "kvc")
        self.size = 2 * system.n
        self.scatter = Scatter.pairs(self.i, self.j, self.size)

    @classmethod
    def check_instance(cls, params, index, scene):  # type: ignore[no-untyped-def]
        return cls.distinct_particles(params, index, ("i", "j"))

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        _, l, n = pair_geometry(x, self.i, self.j)
        V = v.reshape(-1, 2)
        perp = np.stack([-n[:, 1], n[:, 0]], axis=1)
        Fj = (self.kvc / (l * l))[:, None] * (self.kbs[:, None] * perp - (V[self.j] - V[self.i]))
        grad += self.scatter(-Fj)  # +grad U on j is -F_j
