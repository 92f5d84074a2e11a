"""Integrators: convergence order, energy behaviour, the fixed-particle rule, implicit equations."""

from __future__ import annotations

import numpy as np
import pytest

import fosssim.integrators.common as common
from fosssim import Simulation
from fosssim.demos import cloth
from fosssim.scene import ForceSpec, Particle
from helpers import random_scene, spring_pair

ALL = ["explicit-euler", "symplectic-euler", "forward-backward-euler",
       "linearized-implicit-euler", "implicit-euler"]


def run(scene) -> Simulation:  # type: ignore[no-untyped-def]
    sim = Simulation(scene)
    for _ in range(sim.num_steps):
        sim.step()
    return sim


def spring_length_error(integrator: str, dt: float) -> float:
    """|l(T) - l_exact(T)| for a free two-particle spring (reduced mass m/2)."""
    k, l0, s, T = 10.0, 1.0, 0.3, 1.0
    sim = run(spring_pair(k=k, l0=l0, stretch=s, integrator=integrator, dt=dt, duration=T))
    X = sim.x.reshape(-1, 2)
    length = np.linalg.norm(X[1] - X[0])
    exact = l0 + s * np.cos(np.sqrt(2 * k / 1.0) * T)
    return abs(length - exact)


@pytest.mark.parametrize("integrator", ALL)
def test_first_order_convergence_under_dt_halving(integrator: str) -> None:
    errors = [spring_length_error(integrator, 0.01 / 2**k) for k in range(4)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 1.0) < 0.15), (errors, orders)


def energies(integrator: str, dt: float = 0.02, T: float = 20.0) -> np.ndarray:
    sim = Simulation(spring_pair(k=10.0, integrator=integrator, dt=dt, duration=T))
    out = [sim.kinetic_energy() + sim.potential_energy()]
    for _ in range(sim.num_steps):
        sim.step()
        out.append(sim.kinetic_energy() + sim.potential_energy())
    return np.array(out)


def test_explicit_euler_gains_energy() -> None:
    E = energies("explicit-euler", T=5.0)  # short enough that the spring never inverts
    assert E[-1] > 2.0 * E[0]
    assert np.all(np.diff(E) > -1e-12 * E[1:])  # never loses energy on a spring


@pytest.mark.parametrize("integrator", ["symplectic-euler", "forward-backward-euler"])
def test_symplectic_euler_keeps_energy_bounded(integrator: str) -> None:
    E = energies(integrator, T=200.0)
    assert np.max(np.abs(E - E[0])) < 0.1 * E[0]  # oscillates within a band ...
    assert abs(E[-1] - E[0]) < 0.1 * E[0]  # ... and does not drift


@pytest.mark.parametrize("integrator", ["linearized-implicit-euler", "implicit-euler"])
def test_implicit_euler_loses_energy(integrator: str) -> None:
    E = energies(integrator)
    assert E[-1] < 0.5 * E[0]
    assert np.all(np.diff(E) < 1e-12 * E[1:])


@pytest.mark.parametrize("integrator", ALL)
def test_fixed_particle_keeps_its_velocity_and_feels_no_force(integrator: str) -> None:
    scene = spring_pair(k=50.0, integrator=integrator, duration=0.5)
    scene.particles[0] = Particle(m=1.0, px=-0.65, py=0.0, vx=0.3, vy=-0.2, fixed=True)
    scene.forces.append(ForceSpec(type="simplegravity", fx=0.0, fy=-9.8))
    sim = run(scene)
    np.testing.assert_allclose(sim.v[:2], [0.3, -0.2], atol=1e-15)
    np.testing.assert_allclose(sim.x[:2], [-0.65 + 0.3 * sim.t, -0.2 * sim.t], atol=1e-12)
    assert np.abs(sim.v[2:]).max() > 0.1  # the free particle did move


def test_implicit_euler_solves_backward_euler_equations() -> None:
    rng = np.random.default_rng(4)
    forces = [ForceSpec(type="springforce", edge=e, k=20.0, l0=0.7, b=0.3) for e in range(3)]
    forces += [ForceSpec(type="gravitationalforce", i=0, j=3, G=0.5),
               ForceSpec(type="dragdamping", b=0.2)]
    scene = random_scene(rng, 4, forces, [(0, 1), (1, 2), (2, 3)], "implicit-euler", dt=0.05)
    sim = Simulation(scene)
    x0, v0 = sim.x.copy(), sim.v.copy()
    sim.step()
    sys = sim.system
    np.testing.assert_allclose(sim.x, x0 + sim.dt * sim.v, atol=1e-14)
    residual = sys.m * (sim.v - v0) - sim.dt * sys.force(sim.x, sim.v)
    assert np.abs(residual).max() < 1e-8


def test_linearized_implicit_equals_implicit_for_linear_forces() -> None:
    # zero-rest-length springs and drag are linear in (x, v): one Newton step is exact
    rng = np.random.default_rng(5)
    forces = [ForceSpec(type="springforce", edge=e, k=30.0, l0=0.0, b=0.0) for e in range(3)]
    forces.append(ForceSpec(type="dragdamping", b=0.5))
    a = random_scene(rng, 4, forces, [(0, 1), (1, 2), (2, 3)], "linearized-implicit-euler", 0.05)
    b = a.model_copy(update={"integrator": a.integrator.model_copy(update={"type": "implicit-euler"})})
    sa, sb = run(a), run(b)
    np.testing.assert_allclose(sa.x, sb.x, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("damping", [0.0, 0.5])  # symmetric (LDL^T) and unsymmetric (LU) paths
@pytest.mark.parametrize("integrator", ["linearized-implicit-euler", "implicit-euler"])
def test_sparse_solve_matches_dense_solve(integrator: str, damping: float,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    scene = cloth(12, integrator=integrator, dt=0.01, b=damping)  # 288 unknowns: sparse path
    sparse = Simulation(scene)
    for _ in range(5):
        sparse.step()
    monkeypatch.setattr(common, "DENSE_LIMIT", 10**9)
    dense = Simulation(scene)
    for _ in range(5):
        dense.step()
    np.testing.assert_allclose(sparse.x, dense.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sparse.v, dense.v, rtol=0, atol=1e-10)
