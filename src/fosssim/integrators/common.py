"""What the implicit integrators share: the system matrix and its solve."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from fosssim.sparse import Triplets

if TYPE_CHECKING:
    from fosssim.system import System

FloatArray = NDArray[np.float64]

# Below this many unknowns a dense LU is faster than a sparse one (and is what the original does).
DENSE_LIMIT = 200


def system_matrix(system: System, x: FloatArray, v: FloatArray, dt: float) -> sp.csc_matrix:
    """A = M + dt Hv + dt^2 Hx at (x, v), fixed rows and columns set to the identity."""
    H = Triplets()
    H.add(system.diagonal, system.diagonal, system.m)
    H.scale = dt
    system.add_hess_v(x, v, H)
    H.scale = dt * dt
    system.add_hess_x(x, v, H)
    return system.assembler.assemble(H)


def solve(A: sp.csc_matrix, b: FloatArray) -> FloatArray:
    """Solve A y = b by LU: dense for small systems, sparse (SuperLU) otherwise."""
    if A.shape[0] <= DENSE_LIMIT:
        return np.linalg.solve(A.toarray(), b)
    return spla.splu(A, permc_spec="COLAMD").solve(b)
