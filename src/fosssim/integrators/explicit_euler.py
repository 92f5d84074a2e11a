"""Explicit (forward) Euler."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from fosssim import kernels

if TYPE_CHECKING:
    from fosssim.catalogue import FloatArray
    from fosssim.system import System


def explicit_euler(system: System, x: FloatArray, v: FloatArray,
                   dt: float) -> tuple[FloatArray, FloatArray]:
    compiled = kernels.compiled()
    if compiled is not None:  # the forces as below, then steps 2 and 3 in one compiled pass
        return compiled.explicit_update(
            system.gradient(x, v), np.ascontiguousarray(x, np.float64),
            np.ascontiguousarray(v, np.float64), system.m, system.fixed_dofs, float(dt))
    # 1. forces at the start of the step (fixed particles feel none)
    F = system.force(x, v)
    # 2. positions move with the old velocity
    x_new = x + dt * v
    # 3. velocities follow the old forces
    v_new = v + dt * (F / system.m)
    return x_new, v_new
