"""What the implicit integrators share: the system matrix and its solve."""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from fosssim.integrators import pardiso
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


def solve(system: System, A: sp.csc_matrix, b: FloatArray) -> FloatArray:
    """Solve A y = b for a matrix from :func:`system_matrix`.

    Small systems: dense LU. Large symmetric ones (no damped springs): PARDISO (where
    MKL is installed: Cholesky, or LDL^T with pivoting where A is not
    positive definite, on two threads where they pay), else sparse Cholesky (CHOLMOD, where
    scikit-sparse is installed) or else sparse LDL^T (qdldl), whose symbolic
    factorizations are kept between steps, since the pattern does not change; LDL^T also
    where A is not positive definite. Otherwise, or if LDL^T meets a zero pivot: sparse LU
    (SuperLU).
    """
    if A.shape[0] <= DENSE_LIMIT:
        return np.linalg.solve(A.toarray(), b)
    asm = system.assembler
    if asm.is_symmetric(A):
        y = _pardiso_solve(system, A, asm.pattern_version, b)
        if y is None:
            y = _cholesky_solve(system, A, asm.pattern_version, b)
        if y is None:
            y = _ldlt_solve(system, asm.upper(A), asm.pattern_version, b)
        if y is not None:
            return y
    return spla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                     options={"SymmetricMode": True}).solve(b)


def load_solvers() -> None:
    """Import the sparse solvers now (CHOLMOD where installed, and qdldl): a sandbox worker
    calls this before it is confined, since it cannot read them from disk afterwards. (The
    workers leave PARDISO out: see ``sandbox/worker.py``.)"""
    import qdldl  # noqa: F401

    try:
        import sksparse.cholmod  # noqa: F401
    except ImportError:
        pass


def _pardiso_solve(system: System, A: sp.csc_matrix, version: int,
                   b: FloatArray) -> FloatArray | None:
    """PARDISO's solve (``pardiso.py``), its analysis kept on the system; None where it is
    not installed or could not factor A."""
    if not pardiso.available():
        return None
    solver = system.__dict__.get("_pardiso")
    if solver is None:
        solver = system.__dict__["_pardiso"] = pardiso.Pardiso()
    return solver.solve(A, version, b)


def _cholesky_solve(system: System, A: sp.csc_matrix, version: int,
                    b: FloatArray) -> FloatArray | None:
    """CHOLMOD's supernodal Cholesky (scikit-sparse), the symbolic analysis kept while the
    pattern stays; None where scikit-sparse is not installed or A is not positive definite
    (then LDL^T). Several times faster than LDL^T on cloth-sized systems: it factors
    dense supernodes with BLAS where qdldl goes column by column."""
    try:
        from sksparse.cholmod import CholmodError, analyze
    except ImportError:
        return None
    cache: dict[str, Any] = system.__dict__.setdefault("_cholmod", {})
    try:
        with warnings.catch_warnings():
            # the index type conversion it warns about costs a copy, nothing else
            warnings.simplefilter("ignore")
            if cache.get("version") != version:
                cache["factor"] = analyze(A, mode="supernodal")
                cache["version"] = version
            factor = cache["factor"]
            factor.cholesky_inplace(A)
            y = factor(b)
    except CholmodError:  # not positive definite (a compressed stiff spring): LDL^T then
        return None
    return y if np.all(np.isfinite(y)) else None


def _ldlt_solve(system: System, upper: sp.csc_matrix, version: int,
                b: FloatArray) -> FloatArray | None:
    import qdldl

    cache: dict[str, Any] = system.__dict__.setdefault("_ldlt", {})
    try:
        if cache.get("version") == version:
            cache["solver"].update(upper)
        else:
            cache["solver"] = qdldl.Solver(upper)
            cache["version"] = version
        y = cache["solver"].solve(b)
    except ValueError:  # zero pivot: the matrix is singular or too indefinite for LDL^T
        cache.clear()
        return None
    return y if np.all(np.isfinite(y)) else None
