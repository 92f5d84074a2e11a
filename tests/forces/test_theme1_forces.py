"""Finite-difference checks of every Theme 1 force: gradient vs energy, Hessians vs gradient."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.scene import ForceSpec
from fosssim.sparse import Triplets
from fosssim.system import System
from forcecheck import fd_jacobian
from helpers import random_scene

N = 5
EDGES = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 0), (0, 2)]

CASES = {
    "spring": [ForceSpec(type="springforce", edge=e, k=3.0 + e, l0=0.5 + 0.1 * e, b=0.0)
               for e in range(len(EDGES))],
    "damped spring": [ForceSpec(type="springforce", edge=e, k=2.0, l0=0.8, b=0.7 + 0.2 * e)
                      for e in range(len(EDGES))],
    "simple gravity": [ForceSpec(type="simplegravity", fx=0.3, fy=-9.8),
                       ForceSpec(type="simplegravity", fx=-1.0, fy=0.5)],
    "gravitational": [ForceSpec(type="gravitationalforce", i=i, j=j, G=0.7) for i, j in EDGES],
    "constant": [ForceSpec(type="constantforce", fx=1.5, fy=-0.25)],
    "drag": [ForceSpec(type="dragdamping", b=0.4), ForceSpec(type="dragdamping", b=0.1)],
    "vortex": [ForceSpec(type="vortexforce", i=0, j=k, kbs=0.8, kvc=3.0) for k in (1, 2, 3)],
}


def build(name: str, seed: int) -> tuple[System, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    sys = System(random_scene(rng, N, CASES[name], EDGES))
    x = rng.normal(size=2 * N)
    v = rng.normal(size=2 * N)
    return sys, x, v


def dense(sys: System, which: str, x: np.ndarray, v: np.ndarray) -> np.ndarray:
    H = Triplets()
    getattr(sys, f"add_hess_{which}")(x, v, H)
    return H.to_coo(2 * N).toarray()


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("name", [n for n in CASES if n not in ("drag", "vortex")])
def test_gradient_is_derivative_of_energy(name: str, seed: int) -> None:
    sys, x, v = build(name, seed)
    g = sys.gradient(x, v)
    fd = fd_jacobian(lambda z: sys.potential_energy(z, v), x)
    if name == "damped spring":  # damping has no potential: compare the elastic part only
        g = System(random_scene(np.random.default_rng(seed), N,
                                [f.model_copy(update={"b": 0.0}) for f in CASES[name]],
                                EDGES)).gradient(x, v)
    np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-7)
    assert np.abs(g).max() > 1e-3  # the check is not vacuous


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("name", list(CASES))
def test_hess_x_is_derivative_of_gradient(name: str, seed: int) -> None:
    sys, x, v = build(name, seed)
    fd = fd_jacobian(lambda z: sys.gradient(z, v), x)
    H = dense(sys, "x", x, v)
    if not type(sys.forces[0]).has_hess_x:
        assert np.all(H == 0)
        if name == "vortex":  # no Hessian by the spec, though the force depends on x
            assert np.abs(fd).max() > 1e-3
            return
    np.testing.assert_allclose(H, fd, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("name", list(CASES))
def test_hess_v_is_minus_derivative_of_force_in_v(name: str, seed: int) -> None:
    sys, x, v = build(name, seed)
    fd = fd_jacobian(lambda z: sys.gradient(x, z), v)
    H = dense(sys, "v", x, v)
    if name == "vortex":  # explicit-only force: no velocity Hessian by the spec
        assert np.all(H == 0) and np.abs(fd).max() > 1e-3
        return
    np.testing.assert_allclose(H, fd, rtol=1e-5, atol=1e-6)
    if name in ("damped spring", "drag"):
        assert np.abs(H).max() > 1e-3


def test_spring_gradient_matches_spec_formula() -> None:
    sys, x, v = build("damped spring", 7)
    f = sys.forces[0]
    X, V = x.reshape(-1, 2), v.reshape(-1, 2)
    expected = np.zeros_like(X)
    for s in range(f.count):  # the spec's formula, one spring at a time
        i, j = f.i[s], f.j[s]
        d = X[j] - X[i]
        l = np.linalg.norm(d)
        n = d / l
        g = f.k[s] * (l - f.l0[s]) * n + f.b[s] * n * np.dot(n, V[j] - V[i])
        expected[i] -= g
        expected[j] += g
    np.testing.assert_allclose(sys.gradient(x, v), expected.ravel(), rtol=1e-12, atol=1e-12)


def test_vortex_force_matches_spec_formula() -> None:
    sys, x, v = build("vortex", 3)
    f = sys.forces[0]
    X, V = x.reshape(-1, 2), v.reshape(-1, 2)
    expected = np.zeros_like(X)
    for s in range(f.count):
        i, j = f.i[s], f.j[s]
        d = X[j] - X[i]
        l = np.linalg.norm(d)
        n = d / l
        Fj = f.kvc[s] / l**2 * (f.kbs[s] * np.array([-n[1], n[0]]) - (V[j] - V[i]))
        expected[j] -= Fj  # +grad U = -F
        expected[i] += Fj
    np.testing.assert_allclose(sys.gradient(x, v), expected.ravel(), rtol=1e-12, atol=1e-12)


def test_simple_gravity_and_constant_force_scaling() -> None:
    rng = np.random.default_rng(0)
    scene = random_scene(rng, 3, [ForceSpec(type="simplegravity", fx=0.0, fy=-2.0),
                                  ForceSpec(type="constantforce", fx=1.0, fy=0.0)])
    sys = System(scene)
    F = -sys.gradient(sys.x0, sys.v0).reshape(-1, 2)
    m = np.array([p.m for p in scene.particles])
    np.testing.assert_allclose(F[:, 1], -2.0 * m)  # gravity is an acceleration
    np.testing.assert_allclose(F[:, 0], 1.0)  # a constant force is not mass-scaled


def test_drag_force_is_minus_b_v_not_mass_scaled() -> None:
    sys, x, v = build("drag", 1)
    np.testing.assert_allclose(-sys.gradient(x, v), -0.5 * v)
