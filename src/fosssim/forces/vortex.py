"""A vortex around particle i acting on particle j (spec: "vortex")."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from fosssim import kernels
from fosssim.forces.base import FloatArray, Force, Instances, Param
from fosssim.forces.pair import PairTerms
from fosssim.kernels import pairs

if TYPE_CHECKING:
    from fosssim.system import System


class VortexForce(PairTerms, Force):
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
        self.i = np.ascontiguousarray(self.column(instances, "i", np.int64))
        self.j = np.ascontiguousarray(self.column(instances, "j", np.int64))
        self.kbs = np.ascontiguousarray(self.column(instances, "kbs"))
        self.kvc = np.ascontiguousarray(self.column(instances, "kvc"))
        self.size = 2 * system.n

    @classmethod
    def check_instance(cls, params, index, scene):  # type: ignore[no-untyped-def]
        return cls.distinct_particles(params, index, ("i", "j"))

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        compiled = kernels.compiled()
        if compiled is not None and grad.flags.c_contiguous:
            compiled.pairs_add(compiled.VORTEX, np.ascontiguousarray(x, np.float64),
                               np.ascontiguousarray(v, np.float64), self.i, self.j, self.kbs,
                               self.kvc, self.kvc, False, self.blocks, grad)
            return
        grad += self.scatter(pairs.vortex_gradients(x, v, self.i, self.j, self.kbs, self.kvc))
