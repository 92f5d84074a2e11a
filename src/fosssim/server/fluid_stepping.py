"""FluidStepper: a stable-fluids scene behind the session's Stepper interface.

Fluids take no user code, so they always run here, in the session's thread.
Beside the interface (``advance``, ``frame``, ``reset``) it offers ``paint``: the
page's mouse adds dye and pushes the fluid between steps.
"""

from __future__ import annotations

import numpy as np

from fosssim.kinds.fluids.frames import encode_fluid_frame
from fosssim.kinds.fluids.scene import FluidScene
from fosssim.kinds.fluids.simulation import FluidSimulation
from fosssim.server.stepping import SimulationFailed

__all__ = ["FluidStepper"]


class FluidStepper:
    """A :class:`FluidSimulation` stepped for a session; ``n`` is the cells per side."""

    triangles: list[tuple[int, int, int]] = []

    def __init__(self, scene: FluidScene):
        self.sim = FluidSimulation(scene)
        self.scene = scene
        self.n = scene.n
        self.dt = scene.dt
        self.num_steps = scene.num_steps

    @property
    def step_index(self) -> int:
        return self.sim.step_index

    def frame(self) -> bytes:
        return encode_fluid_frame(self.sim.state, self.dt, self.sim.kinetic_energy())

    def advance(self, steps: int, every: int) -> list[bytes]:
        frames: list[bytes] = []
        for k in range(1, steps + 1):
            with np.errstate(over="ignore", invalid="ignore"):
                self.sim.step()
            if self.sim.diverged_at is not None:
                raise SimulationFailed(f"the fluid's velocity became infinite or NaN at step "
                                       f"{self.sim.step_index}; try a smaller dt", frames)
            if k % every == 0 or k == steps:
                frames.append(self.frame())
        return frames

    def paint(self, x: float, y: float, radius: float, dye: float, du: float, dv: float) -> None:
        self.sim.paint(x, y, radius, dye, du, dv)

    def reset(self) -> None:
        self.sim.reset()
