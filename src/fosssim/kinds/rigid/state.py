"""The state of rigid bodies: where each body is and how it moves, after ``step`` steps."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["RigidState"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class RigidState:
    """Per body, float64: ``X`` (N, 2) centre of mass (m), ``theta`` (N,) angle (rad, 0 in
    the scene file), ``V`` (N, 2) velocity of the centre of mass (m/s), ``omega`` (N,)
    angular velocity (rad/s, counter-clockwise positive). ``step``: steps taken."""

    X: FloatArray
    theta: FloatArray
    V: FloatArray
    omega: FloatArray
    step: int = 0

    @property
    def n(self) -> int:
        return int(self.theta.shape[0])

    def qdot(self) -> FloatArray:
        """The generalized velocity (3N,): (V.x, V.y, omega) per body."""
        return np.column_stack([self.V, self.omega]).reshape(-1)

    def with_qdot(self, qdot: FloatArray) -> RigidState:
        """This state with its velocities replaced by ``qdot`` (3N,)."""
        q = np.asarray(qdot, dtype=np.float64).reshape(-1, 3)
        return RigidState(self.X, self.theta, q[:, :2].copy(), q[:, 2].copy(), self.step)

    @staticmethod
    def from_flat(values: FloatArray, step: int = 0) -> RigidState:
        """A state from the trajectory file's layout: per body X.x, X.y, theta, V.x, V.y,
        omega ((6N,) or (N, 6))."""
        a = np.asarray(values, dtype=np.float64).reshape(-1, 6)
        return RigidState(a[:, 0:2].copy(), a[:, 2].copy(), a[:, 3:5].copy(), a[:, 5].copy(),
                          step)

    def flat(self) -> FloatArray:
        """The trajectory file's layout (6N,): per body X.x, X.y, theta, V.x, V.y, omega."""
        return np.column_stack([self.X, self.theta, self.V, self.omega]).reshape(-1)
