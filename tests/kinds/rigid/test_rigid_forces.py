"""Rigid-body forces and integrators: forces and torques are minus the energies'
derivatives (central differences), wind against its closed form, Euler steps against
their closed forms, fixed bodies never move."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.kinds.rigid import (RigidBody, RigidGravity, RigidScene, RigidSimulation,
                                 RigidState, RigidVertex, RigidWind, compile_model)
from fosssim.kinds.rigid.forces import GravityForce, SpringForce
from fosssim.kinds.rigid.step import forces_and_torques
from rigid_scenes import box, polygon, sprung_pair


def _moved(state: RigidState, b: int, what: str, axis: int, h: float) -> RigidState:
    X, theta = state.X.copy(), state.theta.copy()
    if what == "X":
        X[b, axis] += h
    else:
        theta[b] += h
    return RigidState(X, theta, state.V, state.omega, state.step)


def _a_state(model, seed: int) -> RigidState:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    n = model.n
    return RigidState(model.X0 + rng.normal(0, 0.3, (n, 2)), rng.normal(0, 1.0, n),
                      rng.normal(0, 1, (n, 2)), rng.normal(0, 1, n))


@pytest.mark.parametrize("kind", ["gravity", "body-body spring", "body-world spring",
                                  "world-body spring"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_force_and_torque_are_minus_the_energy_gradient(kind: str, seed: int) -> None:
    model = compile_model(sprung_pair())
    force = {"gravity": GravityForce(0.5, -9.81),
             "body-body spring": SpringForce(0, (0.3, 0.2), 1, (-0.2, 0.1), 12.0, 1.5),
             "body-world spring": SpringForce(1, (0.4, -0.3), -1, (2.0, 3.0), 7.0, 0.5),
             "world-body spring": SpringForce(-1, (-1.0, 3.0), 0, (-0.4, 0.25), 20.0, 1.0)}[kind]
    state = _a_state(model, seed)
    F, tau = np.zeros((model.n, 2)), np.zeros(model.n)
    force.accumulate(model, state, F, tau)
    h = 1e-6
    for b in range(model.n):
        for axis in range(2):
            dU = (force.energy(model, _moved(state, b, "X", axis, h))
                  - force.energy(model, _moved(state, b, "X", axis, -h))) / (2 * h)
            assert F[b, axis] == pytest.approx(-dU, rel=1e-6, abs=1e-6)
        dU = (force.energy(model, _moved(state, b, "theta", 0, h))
              - force.energy(model, _moved(state, b, "theta", 0, -h))) / (2 * h)
        assert tau[b] == pytest.approx(-dU, rel=1e-6, abs=1e-6)
    if kind == "gravity":
        assert np.allclose(F, model.M[:, None] * [0.5, -9.81]) and not tau.any()


def test_a_spring_of_zero_length_pushes_nothing() -> None:
    model = compile_model(sprung_pair())
    state = RigidState(model.X0.copy(), np.zeros(2), np.zeros((2, 2)), np.zeros(2))
    X = model.X0[0]
    spring = SpringForce(0, (0.0, 0.0), -1, (float(X[0]), float(X[1])), 10.0, 1.0)
    F, tau = np.zeros((2, 2)), np.zeros(2)
    spring.accumulate(model, state, F, tau)
    assert not F.any() and not tau.any()
    assert spring.energy(model, state) == pytest.approx(5.0)


def _square_scene(points: int, omega: float, wind: tuple[float, float]) -> RigidScene:
    return RigidScene(duration=0.1, integrator="explicit-euler", dt=0.01,
                      vertices=polygon(box(0.0, 0.0, 2.0, 2.0)),
                      bodies=[RigidBody(vertices=[0, 1, 2, 3], omega=omega, r=0.1)],
                      winds=[RigidWind(beta=0.8, fx=wind[0], fy=wind[1], pointsperedge=points)])


@pytest.mark.parametrize("points", [2, 3, 7])
def test_wind_on_a_square_at_rest_and_spinning(points: int) -> None:
    # At rest in a wind w = (3, 0): the side facing it (normal (-1, 0)) and the side
    # away from it (normal (1, 0)) each take beta l (w·n) n = beta l 3 (1, 0).
    model = compile_model(_square_scene(points, 0.0, (3.0, 0.0)))
    F, tau = forces_and_torques(model, RigidState(model.X0, np.zeros(1), np.zeros((1, 2)),
                                                  np.zeros(1)))
    assert np.allclose(F, [[2 * 0.8 * 2.0 * 3.0, 0.0]], atol=1e-12) and abs(tau[0]) < 1e-12
    # Spinning in still air: every side brakes the spin by beta (l / P) omega sum y_j²
    model = compile_model(_square_scene(points, 1.7, (0.0, 0.0)))
    F, tau = forces_and_torques(model, RigidState(model.X0, np.zeros(1), np.zeros((1, 2)),
                                                  np.array([1.7])))
    y = -1.0 + (np.arange(points) + 0.5) * 2.0 / points
    assert np.allclose(F, 0.0, atol=1e-12)
    assert tau[0] == pytest.approx(-4 * 0.8 * (2.0 / points) * 1.7 * float((y * y).sum()))


def _one_body(integrator: str, fixed: bool = False, gravity: bool = True) -> RigidScene:
    return RigidScene(duration=0.37, integrator=integrator, dt=0.01,
                      vertices=[RigidVertex(x=-1, y=0.5, m=1), RigidVertex(x=2, y=0, m=2),
                                RigidVertex(x=0, y=-1, m=3)],
                      bodies=[RigidBody(vertices=[0, 1, 2], vx=0.7, vy=2.0, omega=3.0, r=0.1,
                                        fixed=fixed)],
                      gravity=[RigidGravity(fx=0.0, fy=-9.81)] if gravity else [])


@pytest.mark.parametrize("integrator,offset", [("explicit-euler", -1), ("symplectic-euler", 1)])
def test_euler_steps_under_gravity_match_their_closed_forms(integrator: str, offset: int) -> None:
    sim = RigidSimulation(_one_body(integrator))
    X0, dt, g = sim.model.X0[0].copy(), 0.01, np.array([0.0, -9.81])
    assert sim.steps == 37
    for _ in sim.states():
        pass
    k = sim.step_index
    assert k == 37
    # V_k = V0 + k dt g; X_k = X0 + k dt V0 + dt² g k (k ± 1) / 2
    assert np.allclose(sim.state.V[0], [0.7, 2.0] + k * dt * g, atol=1e-12)
    assert np.allclose(sim.state.X[0], X0 + k * dt * np.array([0.7, 2.0])
                       + dt * dt * g * k * (k + offset) / 2, atol=1e-12)
    assert sim.state.theta[0] == pytest.approx(3.0 * k * dt) and sim.state.omega[0] == 3.0


def test_a_fixed_body_keeps_its_place_and_its_file_velocity() -> None:
    sim = RigidSimulation(_one_body("symplectic-euler", fixed=True))
    X0 = sim.model.X0.copy()
    for _ in sim.states():
        pass
    assert np.array_equal(sim.state.X, X0) and sim.state.theta[0] == 0.0
    assert np.array_equal(sim.state.V, [[0.7, 2.0]]) and sim.state.omega[0] == 3.0


def test_body_constants() -> None:
    model = compile_model(_one_body("explicit-euler"))
    # M = 6, X = (sum m x) / M, I = sum m |x - X|²
    x = np.array([[-1, 0.5], [2, 0], [0, -1]])
    m = np.array([1.0, 2, 3])
    X = (m[:, None] * x).sum(0) / 6
    assert model.M[0] == 6.0 and np.allclose(model.X0[0], X)
    assert model.I[0] == pytest.approx(float((m * ((x - X) ** 2).sum(1)).sum()))
    assert np.allclose(model.body(0), x - X)


def test_energy_of_a_spring_system_is_kept_to_first_order() -> None:
    # symplectic Euler with springs and gravity only: the energy wanders by O(dt), no drift
    scene = sprung_pair().model_copy(update={"integrator": "symplectic-euler", "winds": [],
                                             "duration": 3.0, "dt": 0.001})
    sim = RigidSimulation(scene)
    total = [sum(sim.energies().values()) for _ in sim.states()]
    assert max(total) - min(total) < 0.02 * abs(total[0])


def test_a_force_and_an_integrator_of_ones_own_join_through_the_catalogue() -> None:
    from fosssim.kinds.rigid import RigidCatalogue, RigidForce, RigidState, compile_model, step

    class SteadyTorque(RigidForce):
        xml_name = "rigidbodysteadytorque"

        def __init__(self, torque: float):
            self.torque = torque

        @classmethod
        def from_scene(cls, scene):  # type: ignore[no-untyped-def]
            return [cls(2.5)]

        def energy(self, model, state):  # type: ignore[no-untyped-def]
            return -self.torque * float(state.theta.sum())   # U = -tau theta: tau = -dU/dtheta

        def accumulate(self, model, state, F, tau):  # type: ignore[no-untyped-def]
            tau += self.torque

    def frozen(model, state, F, tau):  # type: ignore[no-untyped-def]
        return RigidState(state.X, state.theta, state.V, state.omega, state.step + 1)

    scene = _one_body("explicit-euler", gravity=False)
    cat = RigidCatalogue.builtin().with_force(SteadyTorque)
    model = compile_model(scene, cat)
    after = step(model, RigidState(model.X0, np.zeros(1), model.V0, model.omega0))
    assert after.omega[0] == pytest.approx(3.0 + 0.01 * 2.5 / model.I[0])
    assert list(cat.forces)[-1] == "rigidbodysteadytorque"
    model = compile_model(scene.model_copy(update={"integrator": "frozen"}),
                          cat.with_integrator("frozen", frozen))
    assert step(model, RigidState(model.X0, np.zeros(1), model.V0, model.omega0)).step == 1
    from fosssim.kinds.rigid import RigidSimulation
    sim = RigidSimulation(scene.model_copy(update={"integrator": "frozen"}),
                          cat.with_integrator("frozen", frozen))
    sim.step()
    assert np.array_equal(sim.state.X, sim.model.X0)
