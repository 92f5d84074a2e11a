"""The implicit integrators' sparse solves without PARDISO (``test_pardiso.py``): CHOLMOD,
LDL^T and LU agree to round-off, and a matrix that is not positive definite falls back to
LDL^T."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import spring_cloth as cloth

from fosssim.integrators import common
from fosssim.integrators.common import solve, system_matrix

sksparse = pytest.importorskip("sksparse.cholmod", reason="scikit-sparse (CHOLMOD) not installed")


@pytest.fixture(autouse=True)
def _no_pardiso(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("FOSSSIM_NO_PARDISO", "1")


@pytest.mark.parametrize("k", [1e3, 1e7])
def test_cholesky_agrees_with_ldlt_and_lu(k: float, monkeypatch: pytest.MonkeyPatch) -> None:
    sys = cloth(30, k, 1.0)
    x = sys.x0 + 1e-3 * np.random.default_rng(0).normal(size=sys.x0.size)
    A = system_matrix(sys, x, 0 * x, 0.01)
    b = np.random.default_rng(1).normal(size=A.shape[0])
    y = solve(sys, A, b)
    assert "factor" in sys.__dict__["_cholmod"]  # CHOLMOD answered
    ldlt = common._ldlt_solve(sys, sys.assembler.upper(A), sys.assembler.pattern_version, b)
    import scipy.sparse.linalg as spla

    lu = spla.spsolve(A.tocsc(), b)
    for other in (ldlt, lu):
        assert np.abs(y - other).max() <= 1e-12 * np.abs(other).max() * max(1.0, k / 1e3)
    assert np.abs(A @ y - b).max() < 1e-9 * np.abs(b).max() * max(1.0, k / 1e3)
    # a second step with the same pattern reuses the analysis and refactors
    A2 = system_matrix(sys, x + 1e-4, 0 * x, 0.01)
    factor = sys.__dict__["_cholmod"]["factor"]
    y2 = solve(sys, A2, b)
    assert sys.__dict__["_cholmod"]["factor"] is factor
    assert np.abs(A2 @ y2 - b).max() < 1e-9 * np.abs(b).max() * max(1.0, k / 1e3)


def test_not_positive_definite_falls_back_to_ldlt() -> None:
    # springs at a third of their rest length, stiff, big step: A has negative eigenvalues
    sys = cloth(12, 1e6, 3.0)
    A = system_matrix(sys, sys.x0, 0 * sys.x0, 0.1)
    b = np.ones(A.shape[0])
    assert common._cholesky_solve(sys, A, sys.assembler.pattern_version, b) is None
    y = solve(sys, A, b)
    assert np.abs(A @ y - b).max() < 1e-6 * np.abs(b).max()
