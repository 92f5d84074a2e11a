"""A correct solution of t1-explicit-euler (the stub filled in)."""

import numpy as np

import fosssim
from fosssim import Param


@fosssim.register_force
class SimpleGravity(fosssim.InstanceForce):
    xml_name = "simplegravity"
    order = 1
    params = (Param("fx"), Param("fy"))

    def energy(self, x, v, p):
        m = self.system.m[0::2]
        return -float(np.sum(m * (p["fx"] * x[:, 0] + p["fy"] * x[:, 1])))

    def gradient(self, x, v, p):
        m = self.system.m[0::2]
        return -m[:, None] * np.array([p["fx"], p["fy"]])


@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    F = system.force(x, v)
    return x + dt * v, v + dt * F / system.m
