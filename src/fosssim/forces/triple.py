"""What forces over particle triples (i1, i2, i3) share: bending hinges and triangles."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from fosssim.forces.base import Force, IntArray
from fosssim.scene import Problem, Scene
from fosssim.sparse import local_pattern, particle_dofs

if TYPE_CHECKING:
    from fosssim.system import System

TRIPLE = ("i1", "i2", "i3")


class TripleForce(Force):
    """Base class: reads i1, i2, i3 of every instance and builds the (K, 6) local pattern once.

    Subclasses declare ``i1``, ``i2``, ``i3`` as particle Params and scatter local
    gradients (K, 6) with ``dofs_flat`` and Hessians (K, 6, 6) with ``rows``/``cols``.
    """

    def __init__(self, instances: Sequence[Mapping[str, Any]], system: System):
        super().__init__(instances, system)
        self.i1 = self.column(instances, "i1", np.int64)
        self.i2 = self.column(instances, "i2", np.int64)
        self.i3 = self.column(instances, "i3", np.int64)
        self.size = 2 * system.n
        dofs = particle_dofs(self.i1, self.i2, self.i3)
        self.dofs_flat = dofs.ravel()
        self.rows, self.cols = local_pattern(dofs)

    @classmethod
    def check_instance(cls, params: Mapping[str, Any], index: int, scene: Scene) -> list[Problem]:
        return cls.distinct_particles(params, index, TRIPLE)

    def triples(self) -> IntArray:
        """The instances' particles as (K, 3) indices (i1, i2, i3), in file order."""
        return np.stack([self.i1, self.i2, self.i3], axis=1)
