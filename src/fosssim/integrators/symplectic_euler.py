"""Symplectic (semi-implicit, forward-backward) Euler."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fosssim.catalogue import FloatArray
    from fosssim.system import System


def symplectic_euler(system: System, x: FloatArray, v: FloatArray,
                     dt: float) -> tuple[FloatArray, FloatArray]:
    # 1. forces at the start of the step (fixed particles feel none)
    F = system.force(x, v)
    # 2. velocities first ...
    v_new = v + dt * (F / system.m)
    # 3. ... then positions move with the new velocity
    x_new = x + dt * v_new
    return x_new, v_new
