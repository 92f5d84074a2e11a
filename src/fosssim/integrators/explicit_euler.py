"""Explicit (forward) Euler."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fosssim.catalogue import FloatArray
    from fosssim.system import System


def explicit_euler(system: System, x: FloatArray, v: FloatArray,
                   dt: float) -> tuple[FloatArray, FloatArray]:
    # 1. forces at the start of the step (fixed particles feel none)
    F = system.force(x, v)
    # 2. positions move with the old velocity
    x_new = x + dt * v
    # 3. velocities follow the old forces
    v_new = v + dt * (F / system.m)
    return x_new, v_new
