"""Symplectic (semi-implicit, forward-backward) Euler."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from fosssim import kernels
from fosssim.kernels.blocks import split

if TYPE_CHECKING:
    from fosssim.catalogue import FloatArray
    from fosssim.system import System

Stepper = Callable[["FloatArray", "FloatArray", float], tuple["FloatArray", "FloatArray"]]


def symplectic_euler(system: System, x: FloatArray, v: FloatArray,
                     dt: float) -> tuple[FloatArray, FloatArray]:
    fused = fused_step(system)
    if fused is not None:  # same bits as the lines below, in one compiled pass
        return fused(x, v, dt)
    compiled = kernels.compiled()
    if compiled is not None:  # the forces as below, then steps 2 and 3 in one compiled pass
        return compiled.symplectic_update(
            system.gradient(x, v), np.ascontiguousarray(x, np.float64),
            np.ascontiguousarray(v, np.float64), system.m, system.fixed_dofs, float(dt))
    # 1. forces at the start of the step (fixed particles feel none)
    F = system.force(x, v)
    # 2. velocities first ...
    v_new = v + dt * (F / system.m)
    # 3. ... then positions move with the new velocity
    x_new = x + dt * v_new
    return x_new, v_new


def fused_step(system: System) -> Stepper | None:
    """The whole step as one compiled kernel, where every force of the system is one the
    kernel knows (springs, simple gravity, constant force, drag: exactly these classes, not
    subclasses) and numba is there; else None (the general path). Built once a system."""
    compiled = kernels.compiled()
    if compiled is None:
        return None
    cache = system.__dict__.setdefault("_fused_symplectic", {})
    if "step" not in cache:
        cache["step"] = _plan(system, compiled)
    return cache["step"]


def _plan(system: System, compiled) -> Stepper | None:  # type: ignore[no-untyped-def]
    from fosssim.forces.constant import ConstantForce
    from fosssim.forces.drag import DragDamping
    from fosssim.forces.simple_gravity import SimpleGravity
    from fosssim.forces.spring import SpringForce

    springs = None
    kinds: list[int] = []
    ax: list[float] = []
    ay: list[float] = []
    for f in system.forces:  # already in the original's application order
        t = type(f)
        if t is SpringForce and springs is None and not kinds:
            springs = f
        elif t is SimpleGravity or t is ConstantForce:
            kind = compiled.MASS_FIELD if t is SimpleGravity else compiled.UNIT_FIELD
            for fx, fy in f.f:
                kinds.append(kind)
                ax.append(float(fx))
                ay.append(float(fy))
        elif t is DragDamping:
            for b in f.b:
                kinds.append(compiled.DRAG)
                ax.append(float(b))
                ay.append(float(b))
        else:
            return None
    n = system.n
    if springs is not None:
        i, j, k, l0, b, damped = (springs.i, springs.j, springs.k, springs.l0, springs.b,
                                  springs.damped)
        blocks = springs.blocks
    else:
        i = j = np.zeros(0, np.int64)
        k = l0 = b = np.zeros(0)
        damped = False
        blocks = split(i, j, n, kernels.threads_for(n))
    m = np.ascontiguousarray(system.m, np.float64)
    fixed = np.ascontiguousarray(system.fixed, np.bool_)
    ops = (np.array(kinds, np.int64), np.array(ax, np.float64), np.array(ay, np.float64))

    def step(x: FloatArray, v: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
        return compiled.symplectic_fused(
            np.ascontiguousarray(x, np.float64), np.ascontiguousarray(v, np.float64), m, fixed,
            i, j, k, l0, b, damped, *ops, dt, blocks)

    return step
