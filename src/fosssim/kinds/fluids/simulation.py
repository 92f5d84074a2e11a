"""FluidSimulation: a fluid scene's model, its state and the step loop; read-outs; painting.

The stateful shell over the pure ``step(model, state)``, for the command line,
the grader's callers and the web app (which paints dye and pushes the fluid
between steps). No I/O, no drawing.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.fluids.model import FluidModel, compile_model
from fosssim.kinds.fluids.scene import FluidScene
from fosssim.kinds.fluids.state import FluidState, initial_state
from fosssim.kinds.fluids.step import divergence, kernels, step
from fosssim.kinds.stepping import SteppedSimulation

__all__ = ["FluidSimulation"]

FloatArray = NDArray[np.float64]


class FluidSimulation(SteppedSimulation[FluidState]):
    """Steps a fluid scene. ``sweeps``: "auto" (compiled where numba is installed), "numpy",
    "numba"."""

    def __init__(self, scene: FluidScene, sweeps: str = "auto"):
        self.scene = scene
        self.model: FluidModel = compile_model(scene)
        self.sweeps = kernels(sweeps)
        self.state: FluidState = initial_state(scene)
        self.diverged_at: int | None = None

    def reset(self) -> None:
        self.state = initial_state(self.scene)
        self.diverged_at = None

    def step(self) -> FluidState:
        self.state = step(self.model, self.state, self.sweeps)
        if self.diverged_at is None and not (np.isfinite(self.state.u).all()
                                             and np.isfinite(self.state.v).all()):
            self.diverged_at = self.state.step
        return self.state

    # --- read-outs ----------------------------------------------------------------
    def kinetic_energy(self) -> float:
        """1/2 sum of u² + v² over the faces, times the cell area h²."""
        s = self.state
        h2 = self.model.h ** 2
        with np.errstate(over="ignore", invalid="ignore"):
            return float(0.5 * h2 * (np.sum(s.u * s.u) + np.sum(s.v * s.v)))

    def max_divergence(self) -> float:
        """max |div u| over the fluid cells (per unit length, in velocity units)."""
        with np.errstate(over="ignore", invalid="ignore"):
            div = divergence(self.state.u, self.state.v, self.model.h) / (-self.model.h * self.model.h)
        return float(np.max(np.abs(div)))

    def total_dye(self) -> float:
        return float(self.state.d.sum())

    # --- painting (the web app) ---------------------------------------------------
    def paint(self, x: float, y: float, radius: float, dye: float = 0.0, du: float = 0.0,
              dv: float = 0.0) -> None:
        """Add ``dye`` to the cells and (du, dv) to the velocity faces in a disc.

        (x, y, radius) are fractions of the box (x rightwards, y downwards from the
        top wall); the amounts fall off linearly to 0 at the disc's edge.
        """
        n = self.model.n
        s = self.state
        cy, cx, r = 0.5 + y * n, 0.5 + x * n, max(radius * n, 0.5)

        def weight(rows: FloatArray, cols: FloatArray) -> FloatArray:
            dist = np.sqrt((rows[:, None] - cy) ** 2 + (cols[None, :] - cx) ** 2)
            return np.clip(1.0 - dist / r, 0.0, 1.0)

        centres = np.arange(n + 2, dtype=np.float64)
        faces = np.arange(n + 1, dtype=np.float64) + 0.5
        d, u, v = s.d.copy(), s.u.copy(), s.v.copy()
        if dye:
            d += dye * weight(centres, centres)
            d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = 0.0
        if du:
            u += du * weight(centres, faces)
            u[0, :] = u[-1, :] = u[:, 0] = u[:, -1] = 0.0
        if dv:
            v += dv * weight(faces, centres)
            v[0, :] = v[-1, :] = v[:, 0] = v[:, -1] = 0.0
        self.state = FluidState(s.step, u, v, d, s.u_diff, s.v_diff, s.u_adv, s.v_adv, s.pressure)
