"""Explicit Euler with simple gravity: fill in the two functions marked below."""

import numpy as np

import fosssim
from fosssim import Param


@fosssim.register_force
class SimpleGravity(fosssim.InstanceForce):
    """A uniform acceleration g = (fx, fy) on every particle."""

    xml_name = "simplegravity"  # replaces the built-in force of this name
    order = 1
    params = (Param("fx", doc="acceleration, x"), Param("fy", doc="acceleration, y"))

    def energy(self, x, v, p):
        m = self.system.m[0::2]  # one mass per particle
        return -float(np.sum(m * (p["fx"] * x[:, 0] + p["fy"] * x[:, 1])))

    def gradient(self, x, v, p):
        # x, v: (N, 2), one row per particle. Return dU/dx, shape (N, 2).
        raise NotImplementedError("fill in SimpleGravity.gradient: dU/dx_i = -m_i g")


@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    """One step; x, v flat (particle i at [2i, 2i+1]). Returns (x_new, v_new)."""
    raise NotImplementedError("fill in explicit_euler: x_new = x + dt v, "
                              "v_new = v + dt F / m")
