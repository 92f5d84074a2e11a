"""Your own forces and integrators, run in the simulation as you press Run (Ctrl+Enter).

A force is a class registered with @fosssim.register_force. Its xml_name is the
element scene files use; its params are the attributes each instance has (the
builder shows them as fields). Write it one instance at a time, as the course does:
x and v hold the positions and velocities of the instance's particles, one row
(x, y) each; p holds its parameters, p["k"], p["edge"], ... Return

    energy(x, v, p)    the potential energy U, a number
    gradient(x, v, p)  dU/dx, one row per particle (the force is -gradient)
    hess_x(x, v, p)    d2U/dx2, a (2k, 2k) matrix for k particles (implicit integrators)
    hess_v(x, v, p)    -dF/dv, the same shape (only for forces that depend on v)

To take the place of a built-in force, give its name: xml_name = "springforce".
"Check derivatives" compares gradient and Hessians with finite differences.
"""

import numpy as np

import fosssim
from fosssim import Param


@fosssim.register_force
class MySpring(fosssim.InstanceForce):
    """A spring along an edge: U = k/2 (l - l0)^2, l the edge's length."""

    xml_name = "myspring"  # "springforce" replaces the built-in spring in every scene
    params = (
        Param("edge", kind="edge", doc="the edge the spring acts along"),
        Param("k", rule="nonnegative", doc="stiffness"),
        Param("l0", rule="nonnegative", doc="rest length"),
    )

    def energy(self, x, v, p):
        l = np.linalg.norm(x[1] - x[0])
        return 0.5 * p["k"] * (l - p["l0"]) ** 2

    def gradient(self, x, v, p):
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        g = p["k"] * (l - p["l0"]) * d / l  # dU/dx of the second particle
        return np.array([-g, g])

    def hess_x(self, x, v, p):
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        n = d / l
        B = p["k"] * (np.outer(n, n) + (l - p["l0"]) / l * (np.eye(2) - np.outer(n, n)))
        return np.block([[B, -B], [-B, B]])


@fosssim.register_integrator("my-euler")  # "explicit-euler" replaces the built-in one
def my_euler(system, x, v, dt):
    """One step of explicit Euler. x, v: flat arrays, particle i at [2i, 2i+1]."""
    F = system.force(x, v)  # -dU/dx of every force; fixed particles feel none
    x_new = x + dt * v  # positions move with the old velocity
    v_new = v + dt * F / system.m  # velocities with the old force (masses repeated per row)
    return x_new, v_new
