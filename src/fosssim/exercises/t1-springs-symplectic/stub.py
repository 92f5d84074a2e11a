"""Springs, drag, gravitation and symplectic Euler: fill in the parts marked below."""

import numpy as np

import fosssim
from fosssim import Param


@fosssim.register_force
class Spring(fosssim.InstanceForce):
    xml_name = "springforce"
    order = 0
    params = (Param("edge", kind="edge"), Param("k", rule="nonnegative"),
              Param("l0", rule="nonnegative"), Param("b", default=0.0, rule="nonnegative"))

    def energy(self, x, v, p):
        return 0.0  # optional: U, for the energy plot (not checked)

    def gradient(self, x, v, p):
        # x, v: (2, 2), the edge's two particles. Return dU/dx, shape (2, 2).
        raise NotImplementedError("fill in Spring.gradient (with the damper b)")


@fosssim.register_force
class Drag(fosssim.InstanceForce):
    xml_name = "dragdamping"
    order = 4
    params = (Param("b", rule="nonnegative"),)

    def gradient(self, x, v, p):
        # x, v: (N, 2), every particle. Return dU/dx, shape (N, 2).
        raise NotImplementedError("fill in Drag.gradient")


@fosssim.register_force
class Gravitation(fosssim.InstanceForce):
    xml_name = "gravitationalforce"
    order = 2
    params = (Param("i", kind="particle"), Param("j", kind="particle"), Param("G"))

    def energy(self, x, v, p):
        return 0.0  # optional: U, for the energy plot (not checked)

    def gradient(self, x, v, p):
        # x, v: (2, 2), particles i and j. Return dU/dx, shape (2, 2).
        raise NotImplementedError("fill in Gravitation.gradient")


@fosssim.register_integrator("symplectic-euler", "forward-backward-euler")
def symplectic_euler(system, x, v, dt):
    """One step; x, v flat (particle i at [2i, 2i+1]). Returns (x_new, v_new)."""
    raise NotImplementedError("fill in symplectic_euler")
