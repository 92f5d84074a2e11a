"""What forces over particle triples (i1, i2, i3) share: bending hinges and triangles."""

from __future__ import annotations

from collections.abc import Mapping
from functools import cached_property
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from fosssim import kernels
from fosssim.forces.base import Force, Instances, IntArray
from fosssim.kernels.blocks import TupleBlocks, split_tuples
from fosssim.scene import Problem, Scene
from fosssim.sparse import Scatter, local_pattern, particle_dofs

if TYPE_CHECKING:
    from fosssim.system import System

TRIPLE = ("i1", "i2", "i3")


class TripleForce(Force):
    """Base class: reads i1, i2, i3 of every instance.

    Subclasses declare ``i1``, ``i2``, ``i3`` as particle Params, add local
    gradients (K, 6) with ``self.scatter`` and local Hessians (K, 6, 6) with
    ``H.add(*self.pattern, ...)`` (the same arrays every step, so the sparse
    pattern is cached); a compiled kernel over the triples splits them with
    ``self.blocks``.
    """

    def __init__(self, instances: Instances, system: System):
        super().__init__(instances, system)
        # contiguous: the compiled kernels are compiled (and warmed) for C-ordered arrays
        self.i1 = np.ascontiguousarray(self.column(instances, "i1", np.int64))
        self.i2 = np.ascontiguousarray(self.column(instances, "i2", np.int64))
        self.i3 = np.ascontiguousarray(self.column(instances, "i3", np.int64))
        self.scatter = Scatter.local(self.dofs, 2 * system.n)

    @property
    def dofs(self) -> IntArray:
        """Degrees of freedom of every instance, (K, 6)."""
        return particle_dofs(self.i1, self.i2, self.i3)

    @cached_property
    def pattern(self) -> tuple[IntArray, IntArray]:
        """Rows and columns of the (K, 6, 6) local Hessians; built on first use only."""
        return local_pattern(self.dofs)

    @classmethod
    def check_instance(cls, params: Mapping[str, Any], index: int, scene: Scene) -> list[Problem]:
        return cls.distinct_particles(params, index, TRIPLE)

    def compiled_kernels(self, builtin: type[TripleForce]) -> ModuleType | None:
        """The compiled elastic kernels (``kernels.elastic_numba``) for an instance of the
        built-in class ``builtin`` itself, else None: they hard-code that class's formulas,
        which a subclass may change."""
        return kernels.compiled_elastic() if type(self) is builtin else None

    @cached_property
    def blocks(self) -> TupleBlocks:
        """The compiled path's split of the particles (speed only: the sums do not change)."""
        n = self.scatter.size // 2
        return split_tuples(self.triples(), n, kernels.threads_for(3 * self.count + n))

    def triples(self) -> IntArray:
        """The instances' particles as (K, 3) indices (i1, i2, i3), in file order."""
        return np.stack([self.i1, self.i2, self.i3], axis=1)
