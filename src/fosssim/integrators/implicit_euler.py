"""Implicit (backward) Euler, solved by Newton's method."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from fosssim.integrators.common import solve, system_matrix

if TYPE_CHECKING:
    from fosssim.catalogue import FloatArray
    from fosssim.system import System

TOLERANCE = 1e-9  # on |ddv|_2, as the original
MAX_ITERATIONS = 100


class NewtonDidNotConverge(RuntimeError):
    """Implicit Euler's Newton iteration did not reach the tolerance."""


def implicit_euler(system: System, x: FloatArray, v: FloatArray,
                   dt: float) -> tuple[FloatArray, FloatArray]:
    # Unknowns: dv, the change of velocity; dx = dt (v + dv) follows from it.
    dx = dt * v
    dv = np.zeros_like(v)
    for _ in range(MAX_ITERATIONS):
        # 1. residual of M dv = dt F(x + dx, v + dv)
        xk, vk = x + dx, v + dv
        rhs = -dt * system.gradient(xk, vk) - system.m * dv
        rhs[system.fixed_dofs] = 0.0
        # 2. Newton step with the Jacobian at the current iterate
        ddv = solve(system, system_matrix(system, xk, vk, dt), rhs)
        dv = dv + ddv
        dx = dt * (v + dv)
        if np.linalg.norm(ddv) < TOLERANCE:
            return x + dx, v + dv
    raise NewtonDidNotConverge(
        f"implicit Euler: Newton's method did not converge in {MAX_ITERATIONS} iterations "
        f"(last |ddv| = {np.linalg.norm(ddv):.3g}); try a smaller dt")
