"""What forces over particle pairs (i, j) share: the plain path's scatter of per-pair
vectors and the compiled path's split of the particles."""

from __future__ import annotations

from functools import cached_property

from fosssim import kernels
from fosssim.forces.base import IntArray
from fosssim.kernels.blocks import Blocks, split
from fosssim.sparse import Scatter


class PairTerms:
    """Mixed into a force class that sets ``i``, ``j`` (K,) int64 and ``size`` (2N)."""

    i: IntArray
    j: IntArray
    size: int

    @cached_property
    def scatter(self) -> Scatter:
        """The plain path's scatter of per-pair vectors (-g on i, +g on j); built on first
        use only."""
        return Scatter.pairs(self.i, self.j, self.size)

    @cached_property
    def blocks(self) -> Blocks:
        """The compiled path's split of the particles (speed only: the sums do not change)."""
        n = self.size // 2
        return split(self.i, self.j, n, kernels.threads_for(self.i.size + n))
