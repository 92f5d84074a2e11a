"""Theme 4's spring between two particles, no edge needed (spec: "Elastic bodies").

W = alpha / (2 l0) (l - l0)^2 with l = |x_i2 - x_i1|: a Hookean spring of
stiffness alpha / l0, so that alpha is a property of the material (a longer
piece of the same rod is softer).
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from fosssim.forces.base import (EYE2, FloatArray, Force, Instances, IntArray, Param, outer,
                                 pair_blocks, pair_geometry)
from fosssim.scene import Problem, Scene
from fosssim.sparse import Scatter, Triplets, local_pattern, pair_dofs

if TYPE_CHECKING:
    from fosssim.system import System


class ElasticBodySpringForce(Force):
    """Spring between particles i1 and i2: W = alpha/(2 l0) (l - l0)^2."""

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
        self.i = self.column(instances, "i1", np.int64)
        self.j = self.column(instances, "i2", np.int64)
        self.l0 = self.column(instances, "l0")
        self.k = self.column(instances, "alpha") / self.l0  # (K,) stiffness
        self.scatter = Scatter.pairs(self.i, self.j, 2 * system.n)

    @cached_property
    def pattern(self) -> tuple[IntArray, IntArray]:
        """Rows and columns of the (K, 4, 4) local Hessians; built on first use only."""
        return local_pattern(pair_dofs(self.i, self.j))

    @classmethod
    def check_instance(cls, params: Mapping[str, Any], index: int, scene: Scene) -> list[Problem]:
        return cls.distinct_particles(params, index, ("i1", "i2"))

    def energy(self, x: FloatArray, v: FloatArray) -> float:
        _, l, _ = pair_geometry(x, self.i, self.j)
        return float(np.sum(0.5 * self.k * (l - self.l0) ** 2))

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        _, l, n = pair_geometry(x, self.i, self.j)
        # +grad W on i2 is (alpha/l0)(l - l0) n; on i1 the opposite.
        grad += self.scatter((self.k * (l - self.l0))[:, None] * n)

    def add_hess_x(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
        _, l, n = pair_geometry(x, self.i, self.j)
        nn = outer(n, n)
        B = self.k[:, None, None] * (nn + ((l - self.l0) / l)[:, None, None] * (EYE2 - nn))
        H.add(*self.pattern, pair_blocks(B))
