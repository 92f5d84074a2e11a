"""The state of a fluid: the velocity on the MAC grid, the dye, and the step's recorded fields."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.fluids.model import dye_field, velocity_pattern
from fosssim.kinds.fluids.scene import FluidScene

__all__ = ["FluidState", "initial_state"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FluidState:
    """Fields after ``step`` steps (shapes in ``fosssim.kinds.fluids.model``).

    ``u`` (N+2, N+1), ``v`` (N+1, N+2), ``d`` (N+2, N+2): the state proper.
    ``u_diff``, ``v_diff`` (after diffusion and, with project, its projection) and
    ``u_adv``, ``v_adv`` (after advection) are what the step computed on the way,
    recorded in the course's trajectory; zeros in the initial state. ``pressure``
    ((N+2, N+2)) is the last projection's, for drawing (zeros when there was none).
    """

    step: int
    u: FloatArray
    v: FloatArray
    d: FloatArray
    u_diff: FloatArray
    v_diff: FloatArray
    u_adv: FloatArray
    v_adv: FloatArray
    pressure: FloatArray

    def t(self, dt: float) -> float:
        return self.step * dt

    def with_fields(self, u: FloatArray, v: FloatArray, d: FloatArray | None = None,
                    step: int | None = None) -> FluidState:
        """This state with its velocity (and dye) replaced, recorded fields zeroed."""
        return from_fields(u, v, self.d if d is None else d, self.step if step is None else step)


def from_fields(u: FloatArray, v: FloatArray, d: FloatArray, step: int = 0) -> FluidState:
    """A state holding copies of (u, v, d), with the recorded fields zero."""
    u = np.array(u, dtype=np.float64)
    v = np.array(v, dtype=np.float64)
    d = np.array(d, dtype=np.float64)
    n = u.shape[1] - 1
    return FluidState(step, u, v, d, np.zeros_like(u), np.zeros_like(v), np.zeros_like(u),
                      np.zeros_like(v), np.zeros((n + 2, n + 2)))


def initial_state(scene: FluidScene) -> FluidState:
    """Frame 0: the scene's velocity pattern and dye blobs."""
    u, v = velocity_pattern(scene.pattern, scene.n)
    return from_fields(u, v, dye_field(scene))
