"""Linear drag on every particle (spec: "drag")."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from fosssim.forces.base import Instances, FloatArray, Force, Param
from fosssim.sparse import Triplets

if TYPE_CHECKING:
    from fosssim.system import System


class DragDamping(Force):
    """F = -b v on every particle (not mass-scaled); dissipative, so no energy."""

    xml_name = "dragdamping"
    order = 4
    has_energy = False
    has_hess_x = False
    has_hess_v = True
    params = (Param("b", rule="nonnegative", doc="drag coefficient"),)

    def __init__(self, instances: Instances, system: System):
        super().__init__(instances, system)
        self.b = self.column(instances, "b")
        self.dofs = np.arange(2 * system.n, dtype=np.int64)

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        for b in self.b:
            grad += b * v

    def add_hess_v(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
        H.add(self.dofs, self.dofs, np.full(self.dofs.size, float(np.sum(self.b))))
