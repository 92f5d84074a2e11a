"""Newtonian attraction between particle pairs (spec: "gravitational")."""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from fosssim.forces.base import (EYE2, FloatArray, Force, Instances, IntArray, Param, outer,
                                 pair_blocks, pair_geometry)
from fosssim.sparse import Scatter, Triplets, local_pattern, pair_dofs

if TYPE_CHECKING:
    from fosssim.system import System


class GravitationalForce(Force):
    """U = -G m_i m_j / l between particles i and j (no softening)."""

    xml_name = "gravitationalforce"
    order = 2
    params = (
        Param("i", "particle", doc="first particle"),
        Param("j", "particle", doc="second particle"),
        Param("G", doc="gravitational constant"),
    )

    def __init__(self, instances: Instances, system: System):
        super().__init__(instances, system)
        self.i = self.column(instances, "i", np.int64)
        self.j = self.column(instances, "j", np.int64)
        m = system.m[0::2]
        self.Gmm = self.column(instances, "G") * m[self.i] * m[self.j]
        self.size = 2 * system.n
        self.scatter = Scatter.pairs(self.i, self.j, self.size)

    @cached_property
    def pattern(self) -> tuple[IntArray, IntArray]:
        """Rows and columns of the (K, 4, 4) local Hessians; built on first use only."""
        return local_pattern(pair_dofs(self.i, self.j))

    @classmethod
    def check_instance(cls, params, index, scene):  # type: ignore[no-untyped-def]
        return cls.distinct_particles(params, index, ("i", "j"))

    def energy(self, x: FloatArray, v: FloatArray) -> float:
        _, l, _ = pair_geometry(x, self.i, self.j)
        return float(np.sum(-self.Gmm / l))

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        _, l, n = pair_geometry(x, self.i, self.j)
        # +grad U on j is (G m_i m_j / l^2) n (pulls j back toward i).
        grad += self.scatter((self.Gmm / (l * l))[:, None] * n)

    def add_hess_x(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
        _, l, n = pair_geometry(x, self.i, self.j)
        B = (self.Gmm / l**3)[:, None, None] * (EYE2 - 3.0 * outer(n, n))
        H.add(*self.pattern, pair_blocks(B))
