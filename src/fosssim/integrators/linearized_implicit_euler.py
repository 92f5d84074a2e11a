"""Linearized implicit Euler: one Newton step of backward Euler."""

from __future__ import annotations

from typing import TYPE_CHECKING

from fosssim.integrators.common import solve, system_matrix

if TYPE_CHECKING:
    from fosssim.catalogue import FloatArray
    from fosssim.system import System


def linearized_implicit_euler(system: System, x: FloatArray, v: FloatArray,
                              dt: float) -> tuple[FloatArray, FloatArray]:
    # 1. linearize about the explicitly predicted positions, at the old velocity
    xp = x + dt * v
    # 2. (M + dt Hv + dt^2 Hx) dv = -dt grad U, fixed particles get dv = 0
    A = system_matrix(system, xp, v, dt)
    rhs = -dt * system.gradient(xp, v)
    rhs[system.fixed_dofs] = 0.0
    dv = solve(system, A, rhs)
    # 3. update the velocity, then move with it
    v_new = v + dv
    x_new = x + dt * v_new
    return x_new, v_new
