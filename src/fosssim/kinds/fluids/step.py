"""One step of stable fluids: diffuse, project, advect, project (spec, "Stable fluids").

``step(model, state)`` is a pure function of its arguments: it returns a new
:class:`FluidState` and changes nothing. The Gauss-Seidel sweeps and the
advection come from a kernel module (``sweeps_numpy`` or its compiled twin
``sweeps_numba``, the same bits); the rest is elementwise numpy.

For a course scene (no extras) the step is the original's, in its order:

1. uD, vD = diffuseU(u), diffuseV(v) with a = visc·dt·N² (a copy when a = 0);
2. with project: uD, vD = project(uD, vD); recorded as u_diff, v_diff;
3. with advect: uA, vA = advect(uD, vD), both from the same pair; recorded as u_adv, v_adv;
4. with project: u, v = project(uA, vA).

The extras act around that: sources and vorticity confinement add to the
velocity before step 1, and the dye is diffused (with diff) and advected along
the final velocity after step 4. They are skipped when off, so a course scene
sees none of their arithmetic.
"""

from __future__ import annotations

from types import ModuleType

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.fluids.model import FluidModel
from fosssim.kinds.fluids.state import FluidState

__all__ = ["step", "project", "divergence", "kernels", "vorticity_force"]

FloatArray = NDArray[np.float64]


def kernels(name: str = "auto") -> ModuleType:
    """The sweep kernels: "numpy", "numba" (compiled; an ImportError without numba) or
    "auto" (numba where it is installed, else numpy)."""
    if name == "numpy":
        from fosssim.kinds.fluids import sweeps_numpy
        return sweeps_numpy
    if name not in ("numba", "auto"):
        raise ValueError(f"unknown kernels '{name}': expected auto, numpy or numba")
    try:
        from fosssim.kinds.fluids import sweeps_numba
    except ImportError:
        if name == "numba":
            raise
        from fosssim.kinds.fluids import sweeps_numpy
        return sweeps_numpy
    return sweeps_numba


def divergence(u: FloatArray, v: FloatArray, h: float) -> FloatArray:
    """The original's div ((N+2, N+2), zero outside 1..N): -h·(v[i,j] - v[i-1,j] + u[i,j] - u[i,j-1]).

    (The negated, h-scaled divergence: the right-hand side of the pressure solve.)
    """
    n = u.shape[1] - 1
    div = np.zeros((n + 2, n + 2))
    div[1:n + 1, 1:n + 1] = -h * (v[1:n + 1, 1:n + 1] - v[0:n, 1:n + 1]
                                  + u[1:n + 1, 1:n + 1] - u[1:n + 1, 0:n])
    return div


def project(u: FloatArray, v: FloatArray, h: float, iterations: int,
            sweeps: ModuleType) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(u, v) made divergence-free, walls and ghosts zero, and the pressure: new arrays."""
    n = u.shape[1] - 1
    u = u.copy()
    v = v.copy()
    u[:, 0] = u[:, n] = 0.0
    u[0, :] = u[n + 1, :] = 0.0
    v[0, :] = v[n, :] = 0.0
    v[:, 0] = v[:, n + 1] = 0.0
    p = sweeps.pressure(divergence(u, v, h), iterations)
    u[1:n + 1, 1:n] -= (p[1:n + 1, 2:n + 1] - p[1:n + 1, 1:n]) / h
    v[1:n, 1:n + 1] -= (p[2:n + 1, 1:n + 1] - p[1:n, 1:n + 1]) / h
    return u, v, p


def vorticity_force(u: FloatArray, v: FloatArray, epsilon: float) -> tuple[FloatArray, FloatArray]:
    """Vorticity confinement (Fedkiw et al. 2001): epsilon·(N x w) on the faces, (u, v) shapes.

    w is the curl at cell centres (central differences of the centre velocities, per
    cell), N the normalised gradient of |w|; the force on a face is the mean of its two
    cells'. The result is an acceleration in velocity units per second; walls and ghosts 0.
    """
    n = u.shape[1] - 1
    uc = np.zeros((n + 2, n + 2))
    vc = np.zeros((n + 2, n + 2))
    uc[1:n + 1, 1:n + 1] = 0.5 * (u[1:n + 1, 0:n] + u[1:n + 1, 1:n + 1])
    vc[1:n + 1, 1:n + 1] = 0.5 * (v[0:n, 1:n + 1] + v[1:n + 1, 1:n + 1])
    # curl with x to the right, y downwards: w = dv/dx - du/dy
    w = np.zeros((n + 2, n + 2))
    w[1:n + 1, 1:n + 1] = 0.5 * (vc[1:n + 1, 2:n + 2] - vc[1:n + 1, 0:n]) \
        - 0.5 * (uc[2:n + 2, 1:n + 1] - uc[0:n, 1:n + 1])
    aw = np.abs(w)
    gx = np.zeros_like(w)
    gy = np.zeros_like(w)
    gx[1:n + 1, 1:n + 1] = 0.5 * (aw[1:n + 1, 2:n + 2] - aw[1:n + 1, 0:n])
    gy[1:n + 1, 1:n + 1] = 0.5 * (aw[2:n + 2, 1:n + 1] - aw[0:n, 1:n + 1])
    norm = np.sqrt(gx * gx + gy * gy) + 1e-12
    gx /= norm
    gy /= norm
    # f = epsilon (N x w e_z): (gy w, -gx w) in (x, y)
    fx = epsilon * gy * w
    fy = -epsilon * gx * w
    fu = np.zeros_like(u)
    fv = np.zeros_like(v)
    fu[1:n + 1, 1:n] = 0.5 * (fx[1:n + 1, 1:n] + fx[1:n + 1, 2:n + 1])
    fv[1:n, 1:n + 1] = 0.5 * (fy[1:n, 1:n + 1] + fy[2:n + 1, 1:n + 1])
    return fu, fv


def _dye_boundary(d: FloatArray) -> FloatArray:
    """Ghost cells copy their fluid neighbour: no dye flows through the walls."""
    d = d.copy()
    d[0, :] = d[1, :]
    d[-1, :] = d[-2, :]
    d[:, 0] = d[:, 1]
    d[:, -1] = d[:, -2]
    return d


def step(model: FluidModel, state: FluidState, sweeps: ModuleType | None = None) -> FluidState:
    """The state one step later (``sweeps``: the kernel module; default ``kernels()``)."""
    sw = sweeps if sweeps is not None else kernels()
    u, v = state.u, state.v
    with np.errstate(over="ignore", invalid="ignore"):
        if model.has_sources:
            u = u + model.dt * model.u_accel
            v = v + model.dt * model.v_accel
        if model.vorticity > 0:
            fu, fv = vorticity_force(u, v, model.vorticity)
            u = u + model.dt * fu
            v = v + model.dt * fv
        if model.a != 0:
            u_d = sw.diffuse_u(u, model.a, model.iterations)
            v_d = sw.diffuse_v(v, model.a, model.iterations)
        else:
            u_d, v_d = u.copy(), v.copy()
        p = np.zeros(model.cell_shape)
        if model.project:
            u_d, v_d, p = project(u_d, v_d, model.h, model.iterations, sw)
        if model.advect:
            u_a = sw.advect_u(u_d, v_d, model.dt0)
            v_a = sw.advect_v(u_d, v_d, model.dt0)
        else:
            u_a, v_a = u_d.copy(), v_d.copy()
        if model.project:
            u_new, v_new, p = project(u_a, v_a, model.h, model.iterations, sw)
        else:
            u_new, v_new = u_a.copy(), v_a.copy()
        d = _step_dye(model, state.d, u_new, v_new, sw)
    return FluidState(state.step + 1, u_new, v_new, d, u_d, v_d, u_a, v_a, p)


def _step_dye(model: FluidModel, d: FloatArray, u: FloatArray, v: FloatArray,
              sw: ModuleType) -> FloatArray:
    """Dye after sources, diffusion (a = diff·dt·N²) and advection; untouched while there is
    none (the course's marker density stays exactly 0)."""
    if model.dye_rate.any():
        d = d + model.dt * model.dye_rate
    elif not d.any():
        return d
    if model.a_dye != 0:
        d = sw.diffuse_cells(_dye_boundary(d), model.a_dye, model.iterations)
    if model.advect:
        d = sw.advect_cells(_dye_boundary(d), u, v, model.dt0)
    n = model.n
    d = d.copy()
    d[0, :] = d[n + 1, :] = d[:, 0] = d[:, n + 1] = 0.0
    return d
