"""The compiled spring Hessians give the numpy path's bits, and the implicit step with them
is the plain path's step."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.demos import cloth_arrays
from fosssim.forces import SimpleGravity, SpringForce
from fosssim.integrators import implicit_euler, linearized_implicit_euler
from fosssim.integrators.common import system_matrix
from fosssim.kernels.hessians_numba import spring_hessians
from fosssim.sparse import Triplets
from fosssim.system import System

rng = np.random.default_rng(11)


def cloth_system(g: int, b: float = 0.0, rng: np.random.Generator = rng) -> System:
    x, m, fixed, edges, l0 = cloth_arrays(g)
    k = len(edges)
    return System.from_arrays(x, np.zeros_like(x), m, fixed=fixed, edges=edges, forces=[
        (SpringForce, {"edge": np.arange(k), "k": rng.uniform(1.0, 1e4, k),
                       "l0": l0 * rng.uniform(0.5, 1.5, k), "b": np.full(k, b)}),
        (SimpleGravity, {"fx": [0.0], "fy": [-9.81]})])


def plain_hessian(monkeypatch: pytest.MonkeyPatch, sys: System, x: np.ndarray,
                  scale: float) -> Triplets:
    monkeypatch.setenv("FOSSSIM_KERNELS", "numpy")
    H = Triplets()
    H.scale = scale
    sys.forces[0].add_hess_x(x, np.zeros_like(x), H)
    monkeypatch.delenv("FOSSSIM_KERNELS")
    return H


@pytest.mark.parametrize("scale", [1.0, 1e-4, 3.7])
def test_spring_hessians_are_the_numpy_blocks_bit_for_bit(monkeypatch: pytest.MonkeyPatch,
                                                          scale: float) -> None:
    sys = cloth_system(12)
    x = sys.x0 + 0.05 * rng.normal(size=sys.x0.size)  # stretched and compressed springs
    ref = plain_hessian(monkeypatch, sys, x, scale)
    H = Triplets()
    H.scale = scale
    sys.forces[0].add_hess_x(x, np.zeros_like(x), H)
    assert len(H.vals) == 1 and H.vals[0].shape == ref.vals[0].shape
    np.testing.assert_array_equal(H.vals[0], ref.vals[0])
    assert H.rows[0] is ref.rows[0] and H.cols[0] is ref.cols[0]  # the same cached pattern


def test_spring_hessians_are_the_finite_differences_of_the_gradient() -> None:
    sys = cloth_system(5)
    f = sys.forces[0]
    x = sys.x0 + 0.05 * rng.normal(size=sys.x0.size)
    n = x.size
    dense = np.zeros((n, n))
    rows, cols = f.pattern
    np.add.at(dense, (rows.ravel(), cols.ravel()), spring_hessians(x, f.i, f.j, f.k, f.l0, 1.0)
              .ravel())
    h = 1e-6
    for c in rng.choice(n, 12, replace=False):
        e = np.zeros(n)
        e[c] = h
        gp, gm = np.zeros(n), np.zeros(n)
        f.add_gradient(x + e, np.zeros(n), gp)
        f.add_gradient(x - e, np.zeros(n), gm)
        fd = (gp - gm) / (2 * h)
        np.testing.assert_allclose(dense[:, c], fd, rtol=1e-5, atol=1e-4 * np.abs(fd).max())


def test_undamped_springs_add_no_velocity_hessian() -> None:
    sys = cloth_system(6)
    H = Triplets()
    sys.forces[0].add_hess_v(sys.x0, sys.v0, H)
    assert H.vals == []
    damped = cloth_system(6, b=0.5)
    H = Triplets()
    damped.forces[0].add_hess_v(damped.x0, damped.v0, H)
    assert len(H.vals) == 1 and np.abs(H.vals[0]).max() > 0


@pytest.mark.parametrize("step", [linearized_implicit_euler, implicit_euler])
@pytest.mark.parametrize("b", [0.0, 0.3])
def test_implicit_steps_are_the_plain_paths_steps(monkeypatch: pytest.MonkeyPatch, step,  # type: ignore[no-untyped-def]
                                                  b: float) -> None:
    # 15x15: 450 dof, above the dense limit, so the sparse Cholesky path runs; a generator
    # of its own, so that the cloth does not depend on which tests ran before (some random
    # stiffnesses need more than Newton's 100 iterations at this dt)
    own = np.random.default_rng(5)
    sys = cloth_system(15, b, own)
    x0 = sys.x0 + 1e-3 * own.normal(size=sys.x0.size)
    v0 = own.normal(size=x0.size)
    fast = step(sys, x0, v0, 0.01)
    fast_matrix = system_matrix(sys, x0, v0, 0.01).toarray()
    monkeypatch.setenv("FOSSSIM_KERNELS", "numpy")
    plain_sys = cloth_system(15, b, own)
    plain_sys.forces[0].k[:] = sys.forces[0].k
    plain_sys.forces[0].l0[:] = sys.forces[0].l0
    plain = step(plain_sys, x0, v0, 0.01)
    np.testing.assert_array_equal(fast_matrix, system_matrix(plain_sys, x0, v0, 0.01).toarray())
    np.testing.assert_array_equal(fast[0], plain[0])
    np.testing.assert_array_equal(fast[1], plain[1])
