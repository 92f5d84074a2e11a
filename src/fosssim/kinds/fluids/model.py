"""The MAC grid a fluid scene compiles to: sizes, constants, and the initial fields.

Layout (the original's; row-major ``[i, j]``, i = row downwards along v, j =
column rightwards along u), for N cells per side:

- ``u``: (N+2, N+1); ``u[i, j]`` sits at (i, j + 0.5). Columns 0 and N are the
  walls' faces, rows 0 and N+1 ghosts.
- ``v``: (N+1, N+2); ``v[i, j]`` sits at (i + 0.5, j). Rows 0 and N are the
  walls' faces, columns 0 and N+1 ghosts.
- ``d`` (dye) and ``p`` (pressure): (N+2, N+2), cell (i, j) centred at (i, j);
  fluid cells are i, j in 1..N.

Velocities are in cells per unit time scaled by h = 1/N (the original's units):
a trace back over dt moves dt·N·u cells.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.fluids.scene import FluidScene

__all__ = ["FluidModel", "compile_model", "velocity_pattern", "dye_field", "source_masks"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FluidModel:
    """What a step needs, fixed for a run (arrays are read only).

    ``a``: viscosity's Gauss-Seidel weight visc·dt·N²; ``a_dye``: the dye's, diff·dt·N²;
    ``dt0`` = dt·N, the trace-back length per unit velocity, in cells.
    """

    n: int
    dt: float
    h: float
    iterations: int
    visc: float
    diff: float
    advect: bool
    project: bool
    vorticity: float
    a: float
    a_dye: float
    dt0: float
    dye_rate: FloatArray = field(repr=False)      # (N+2, N+2): dye added per second
    u_accel: FloatArray = field(repr=False)       # (N+2, N+1)
    v_accel: FloatArray = field(repr=False)       # (N+1, N+2)

    @property
    def has_sources(self) -> bool:
        return bool(self.dye_rate.any() or self.u_accel.any() or self.v_accel.any())

    @property
    def u_shape(self) -> tuple[int, int]:
        return (self.n + 2, self.n + 1)

    @property
    def v_shape(self) -> tuple[int, int]:
        return (self.n + 1, self.n + 2)

    @property
    def cell_shape(self) -> tuple[int, int]:
        return (self.n + 2, self.n + 2)

    def with_visc(self, visc: float) -> FluidModel:
        """The same model with another viscosity (the grader takes it from each frame)."""
        from dataclasses import replace
        return replace(self, visc=visc, a=visc * self.dt * self.n * self.n)


def compile_model(scene: FluidScene) -> FluidModel:
    """The scene's constants and source fields; the scene is assumed checked."""
    n, dt = scene.n, scene.dt
    dye_rate, u_accel, v_accel = source_masks(scene)
    return FluidModel(
        n=n, dt=dt, h=1.0 / n, iterations=scene.iterations, visc=scene.visc, diff=scene.diff,
        advect=scene.advect, project=scene.project, vorticity=scene.vorticity,
        # The original's order of operations (visc·dt·N·N, dt·N): other orders round differently.
        a=scene.visc * dt * n * n, a_dye=scene.diff * dt * n * n, dt0=dt * n,
        dye_rate=dye_rate, u_accel=u_accel, v_accel=v_accel)


def velocity_pattern(code: int, n: int = 64) -> tuple[FloatArray, FloatArray]:
    """The course's initial velocity patterns, (u, v); any unknown code is a fluid at rest.

    For N = 64 the ranges are the original's (L = 12..51, rows 53..64, columns
    13, 32, 52); for other N they scale with the grid (same fractions of the box).
    """
    u = np.zeros((n + 2, n + 1))
    v = np.zeros((n + 1, n + 2))

    def at(k: int) -> int:  # index k of the 64-grid, on this grid
        return k if n == 64 else max(0, min(n, round(k * n / 64)))

    lo, hi = at(12), at(51) + 1  # L = 12..51
    L = slice(lo, hi)
    if code == 1:
        u[L, L] = 0.8
        v[L, L] = 0.8
    elif code == 2:
        k = np.arange(lo, hi)
        u[k, k] = 0.8
        v[k, k] = 0.8
    elif code == 3:
        v[L, at(13)] = -1.6
        v[L, at(52)] = -1.6
    elif code == 4:
        u[n, L] = 2.4
    elif code == 5:
        u[at(53):n + 1, L] = 2.4
    elif code == 8:
        v[L, at(32)] = 0.8
    elif code == 9:
        v[L, at(32)] = -0.8
    return u, v


def _disc(n: int, rows: FloatArray, cols: FloatArray, x: float, y: float,
          radius: float) -> NDArray[np.bool_]:
    """Which grid points (row, col positions in cell units) lie in the disc (box fractions)."""
    # Cell centres run 1..N, the walls sit at 0.5 and N + 0.5: fraction f is at 0.5 + f·N.
    cy, cx, r = 0.5 + y * n, 0.5 + x * n, radius * n
    return (rows[:, None] - cy) ** 2 + (cols[None, :] - cx) ** 2 <= r * r


def dye_field(scene: FluidScene) -> FloatArray:
    """The dye at t = 0, (N+2, N+2): the blobs' amounts summed over the fluid cells."""
    n = scene.n
    d = np.zeros((n + 2, n + 2))
    centres = np.arange(n + 2, dtype=np.float64)
    for blob in scene.dye:
        d += blob.amount * _disc(n, centres, centres, blob.x, blob.y, blob.radius)
    d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = 0.0
    return d


def source_masks(scene: FluidScene) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Per-second dye on cells and accelerations on u and v faces from the scene's sources."""
    n = scene.n
    dye = np.zeros((n + 2, n + 2))
    au = np.zeros((n + 2, n + 1))
    av = np.zeros((n + 1, n + 2))
    centres = np.arange(n + 2, dtype=np.float64)
    faces = np.arange(n + 1, dtype=np.float64) + 0.5
    for s in scene.sources:
        dye += s.dye * _disc(n, centres, centres, s.x, s.y, s.radius)
        au += s.u * _disc(n, centres, faces, s.x, s.y, s.radius)
        av += s.v * _disc(n, faces, centres, s.x, s.y, s.radius)
    dye[0, :] = dye[-1, :] = dye[:, 0] = dye[:, -1] = 0.0
    au[0, :] = au[-1, :] = au[:, 0] = au[:, -1] = 0.0
    av[0, :] = av[-1, :] = av[:, 0] = av[:, -1] = 0.0
    return dye, au, av
