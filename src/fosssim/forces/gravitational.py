"""Newtonian attraction between particle pairs (spec: "gravitational")."""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from fosssim import kernels
from fosssim.forces.base import (EYE2, FloatArray, Force, Instances, IntArray, Param, outer,
                                 pair_blocks, pair_geometry)
from fosssim.forces.pair import PairTerms
from fosssim.kernels import pairs
from fosssim.kernels.tuning import ThreadTuner
from fosssim.sparse import Triplets, local_pattern, pair_dofs

if TYPE_CHECKING:
    from fosssim.system import System


class GravitationalForce(PairTerms, Force):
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
        self.i = np.ascontiguousarray(self.column(instances, "i", np.int64))
        self.j = np.ascontiguousarray(self.column(instances, "j", np.int64))
        m = system.m[0::2]
        G = self.column(instances, "G")
        self.Gmm = G * m[self.i] * m[self.j]
        self.size = 2 * system.n
        self.m = np.ascontiguousarray(system.m, np.float64)
        # Every pair i < j in np.triu_indices order with one G: the compiled path then
        # computes each pair once for both of its ends (the pair symmetry), same bits.
        self.all_pairs_G: float | None = None
        n = system.n
        if (n > 1 and self.count == n * (n - 1) // 2 and np.all(G == G[0])
                and _is_triu(self.i, self.j, n)):
            self.all_pairs_G = float(G[0])

    @cached_property
    def columns(self) -> IntArray:
        """The compiled all-pairs path's column blocks (speed only)."""
        compiled = kernels.compiled()
        # two threads pay from about this many pairs (see blocks.PARALLEL_THRESHOLD)
        parts = kernels.threads_for(self.count) if self.count >= 500_000 else 1
        assert compiled is not None
        return compiled.allpairs_columns(self.size // 2, parts)

    @cached_property
    def tuner(self) -> ThreadTuner:
        """How many threads the column blocks run on, by measuring (speed only)."""
        return ThreadTuner(self.columns.size - 1)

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
        # +grad U on j is (G m_i m_j / l^2) n (pulls j back toward i).
        compiled = kernels.compiled()
        if compiled is not None and grad.flags.c_contiguous:
            xc = np.ascontiguousarray(x, np.float64)
            if self.all_pairs_G is not None:
                compiled.allpairs_gravity_add(xc, self.m, self.all_pairs_G, self.columns, grad,
                                              self.tuner)
            else:
                compiled.pairs_add(compiled.GRAVITY, xc, xc, self.i, self.j, self.Gmm,
                                   self.Gmm, self.Gmm, False, self.blocks, grad)
            return
        grad += self.scatter(pairs.gravity_gradients(x, self.i, self.j, self.Gmm))

    def add_hess_x(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
        _, l, n = pair_geometry(x, self.i, self.j)
        B = (self.Gmm / l**3)[:, None, None] * (EYE2 - 3.0 * outer(n, n))
        H.add(*self.pattern, pair_blocks(B))


def _is_triu(i: IntArray, j: IntArray, n: int) -> bool:
    """Whether (i, j) are exactly np.triu_indices(n, 1): rows in order, each row's columns
    i+1..n-1 in order."""
    ti, tj = np.triu_indices(n, 1)
    return bool(np.array_equal(i, ti) and np.array_equal(j, tj))
