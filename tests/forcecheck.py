"""Finite-difference and invariance checks shared by the force tests."""

from __future__ import annotations

import numpy as np

from fosssim.forces.base import Force
from fosssim.scene import ForceSpec, Particle, Scene
from fosssim.sparse import Triplets
from fosssim.system import System


def system_with(points: np.ndarray, forces: list[ForceSpec]) -> System:
    """A system of unit-mass particles at ``points`` (N, 2) with ``forces``."""
    ps = [Particle(m=1.0, px=float(p[0]), py=float(p[1])) for p in points]
    return System(Scene(particles=ps, forces=forces))


def only_force(system: System) -> Force:
    (force,) = system.forces
    return force


def dense_hess_x(force: Force, x: np.ndarray, v: np.ndarray) -> np.ndarray:
    H = Triplets()
    force.add_hess_x(x, v, H)
    return H.to_coo(len(x)).toarray()


def gradient(force: Force, x: np.ndarray, v: np.ndarray) -> np.ndarray:
    g = np.zeros_like(x)
    force.add_gradient(x, v, g)
    return g


def fd_jacobian(f, z: np.ndarray, h: float = 1e-6) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Central differences of f: R^n -> R^m (or R), column k = d f / d z_k."""
    cols = []
    for k in range(z.size):
        e = np.zeros_like(z)
        e[k] = h
        cols.append((np.asarray(f(z + e)) - np.asarray(f(z - e))) / (2 * h))
    return np.stack(cols, axis=-1)


def fd_gradient(force: Force, x: np.ndarray, v: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences of the energy."""
    return fd_jacobian(lambda z: force.energy(z, v), x, h)


def fd_hessian(force: Force, x: np.ndarray, v: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences of the gradient (column k = d grad / d x_k)."""
    return fd_jacobian(lambda z: gradient(force, z, v), x, h)


def assert_derivatives(force: Force, x: np.ndarray, rtol: float = 1e-6) -> None:
    """Gradient matches the energy and the Hessian the gradient, to FD accuracy."""
    v = np.zeros_like(x)
    g = gradient(force, x, v)
    scale = max(1.0, float(np.abs(g).max()))
    np.testing.assert_allclose(g, fd_gradient(force, x, v), atol=rtol * scale, rtol=0)
    H = dense_hess_x(force, x, v)
    hscale = max(1.0, float(np.abs(H).max()))
    np.testing.assert_allclose(H, fd_hessian(force, x, v), atol=rtol * hscale, rtol=0)
    np.testing.assert_allclose(H, H.T, atol=1e-12 * hscale, rtol=0)


def rigidly_moved(x: np.ndarray, angle: float, shift: tuple[float, float]) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    return (x.reshape(-1, 2) @ R.T + np.asarray(shift)).ravel()
