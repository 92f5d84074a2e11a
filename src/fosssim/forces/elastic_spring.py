"""Theme 4's spring between two particles, no edge needed (spec: "Elastic bodies").

W = alpha / (2 l0) (l - l0)^2 with l = |x_i2 - x_i1|: a Hookean spring of
stiffness alpha / l0, so that alpha is a property of the material (a longer
piece of the same rod is softer).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from fosssim.forces.base import Force, Instances, Param
from fosssim.forces.spring import HookeanPairs
from fosssim.scene import Problem, Scene

if TYPE_CHECKING:
    from fosssim.system import System


class ElasticBodySpringForce(HookeanPairs, Force):
    """Spring between particles i1 and i2: W = alpha/(2 l0) (l - l0)^2 (the springforce's
    energy, derivatives and kernels with k = alpha / l0 and no damping)."""

    xml_name = "elasticbodyspringforce"
    order = 10
    params = (
        Param("i1", "particle", doc="first particle"),
        Param("i2", "particle", doc="second particle"),
        Param("alpha", rule="nonnegative", doc="stiffness times rest length (force)"),
        Param("l0", rule="positive", doc="rest length"),
    )

    def __init__(self, instances: Instances, system: System):
        super().__init__(instances, system)
        self.i = np.ascontiguousarray(self.column(instances, "i1", np.int64))
        self.j = np.ascontiguousarray(self.column(instances, "i2", np.int64))
        self.l0 = np.ascontiguousarray(self.column(instances, "l0"))
        self.k = self.column(instances, "alpha") / self.l0  # (K,) stiffness
        self.b = np.zeros_like(self.k)
        self.damped = False
        self.size = 2 * system.n

    @classmethod
    def check_instance(cls, params: Mapping[str, Any], index: int, scene: Scene) -> list[Problem]:
        return cls.distinct_particles(params, index, ("i1", "i2"))
