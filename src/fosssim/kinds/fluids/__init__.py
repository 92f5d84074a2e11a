"""Stable fluids (Theme 5 of the course): a velocity field on a MAC grid, diffused,
advected semi-Lagrangian and projected divergence-free, bit for bit as the original.

Parts, as every kind has them:

- ``scene``: :class:`FluidScene` (pydantic), the XML/JSON form; ``check_fluid_scene``;
- ``xml``: reading (located errors) and writing the course's elements and the extras;
- ``model``: :class:`FluidModel`, what a scene compiles to (grid, constants, sources),
  and the course's velocity patterns;
- ``state``: :class:`FluidState` (u, v, dye, and the step's recorded fields);
- ``step``: ``step(model, state) -> state``, pure; ``project``, ``divergence``;
- ``advection``: the original's interpolation and trace back (elementwise numpy);
- ``sweeps_numpy`` / ``sweeps_numba``: the Gauss-Seidel sweeps, vectorized along
  anti-diagonals, and compiled loops: the same bits;
- ``simulation``: :class:`FluidSimulation` (state + loop + read-outs + painting);
- ``trajectory``: the course's binary frames and a .npz; ``grading``: its rule.
"""

from fosssim.kinds.fluids.grading import FluidGradeReport, grade_fluid
from fosssim.kinds.fluids.model import FluidModel, compile_model, velocity_pattern
from fosssim.kinds.fluids.scene import DyeBlob, FluidScene, FluidSource, check_fluid_scene
from fosssim.kinds.fluids.simulation import FluidSimulation
from fosssim.kinds.fluids.state import FluidState, initial_state
from fosssim.kinds.fluids.step import kernels, project, step
from fosssim.kinds.fluids.trajectory import (FluidBinWriter, FluidNpzWriter, FluidTrajectory,
                                             read_fluid_bin, read_fluid_npz,
                                             read_fluid_trajectory)

__all__ = [
    "FluidScene", "DyeBlob", "FluidSource", "check_fluid_scene",
    "FluidModel", "compile_model", "velocity_pattern",
    "FluidState", "initial_state", "step", "project", "kernels",
    "FluidSimulation",
    "FluidTrajectory", "FluidBinWriter", "FluidNpzWriter", "read_fluid_bin", "read_fluid_npz",
    "read_fluid_trajectory",
    "FluidGradeReport", "grade_fluid",
]
