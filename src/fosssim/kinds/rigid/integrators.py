"""Time integrators of rigid bodies: one step of length dt from the step's forces.

A ``RigidIntegrator`` takes the model, the state at the start of the step, and
the forces F (N, 2) and torques tau (N,) computed from that state, and returns
the new state; it changes nothing it is given. Fixed bodies are never
integrated: they keep their position, angle and (file) velocity.

- explicit Euler: X += dt V; theta += dt omega; V += (dt F)·(1/M); omega += dt tau / I;
- symplectic Euler: V and omega first, then X and theta with the new ones.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.rigid.state import RigidState

if TYPE_CHECKING:
    from fosssim.kinds.rigid.model import RigidModel

__all__ = ["RigidIntegrator", "explicit_euler", "symplectic_euler", "BUILTIN_RIGID_INTEGRATORS"]

FloatArray = NDArray[np.float64]


class RigidIntegrator(Protocol):
    def __call__(self, model: RigidModel, state: RigidState, F: FloatArray,
                 tau: FloatArray) -> RigidState: ...


def _velocity_update(model: RigidModel, state: RigidState, F: FloatArray,
                     tau: FloatArray) -> tuple[FloatArray, FloatArray]:
    dt = model.dt
    # the original's order of operations: (dt F) times the reciprocal of M; (dt tau) / I
    V = state.V + (dt * F) * (1.0 / model.M)[:, None]
    omega = state.omega + dt * tau / model.I
    return V, omega


def _keep_fixed(model: RigidModel, new: FloatArray, old: FloatArray) -> FloatArray:
    if model.fixed.any():
        new[model.fixed] = old[model.fixed]
    return new


def explicit_euler(model: RigidModel, state: RigidState, F: FloatArray,
                   tau: FloatArray) -> RigidState:
    dt = model.dt
    X = state.X + dt * state.V
    theta = state.theta + dt * state.omega
    V, omega = _velocity_update(model, state, F, tau)
    return RigidState(_keep_fixed(model, X, state.X), _keep_fixed(model, theta, state.theta),
                      _keep_fixed(model, V, state.V), _keep_fixed(model, omega, state.omega),
                      state.step + 1)


def symplectic_euler(model: RigidModel, state: RigidState, F: FloatArray,
                     tau: FloatArray) -> RigidState:
    dt = model.dt
    V, omega = _velocity_update(model, state, F, tau)
    V = _keep_fixed(model, V, state.V)
    omega = _keep_fixed(model, omega, state.omega)
    X = state.X + dt * V
    theta = state.theta + dt * omega
    return RigidState(_keep_fixed(model, X, state.X), _keep_fixed(model, theta, state.theta),
                      V, omega, state.step + 1)


BUILTIN_RIGID_INTEGRATORS: dict[str, RigidIntegrator] = {
    "explicit-euler": explicit_euler,
    "symplectic-euler": symplectic_euler,
}
