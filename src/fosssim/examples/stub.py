"""Your own forces and integrators. Run (Ctrl+Enter) puts them
into the simulation at once.

A force is a class registered with @fosssim.register_force.
xml_name is the element scene files use; params are the
attributes of each instance (the builder shows them as fields).
Write it one instance at a time, as the course does: x and v
hold the positions and velocities of the instance's particles,
one row (x, y) each; p holds its parameters: p["k"], p["edge"].

    energy(x, v, p)    the potential energy U, a number
    gradient(x, v, p)  dU/dx, one row per particle (F = -dU/dx)
    hess_x(x, v, p)    d2U/dx2, (2k, 2k) for k particles
    hess_v(x, v, p)    -dF/dv, the same (forces that depend on v)

The Hessians are for the implicit integrators. To replace a
built-in force, use its name: xml_name = "springforce".
"Check derivatives" compares gradient and Hessians with finite
differences.
"""

import numpy as np

import fosssim
from fosssim import Param


@fosssim.register_force
class MySpring(fosssim.InstanceForce):
    """A spring along an edge: U = k/2 (l - l0)^2."""

    xml_name = "myspring"  # "springforce": replaces the built-in
    params = (
        Param("edge", kind="edge", doc="the spring's edge"),
        Param("k", rule="nonnegative", doc="stiffness"),
        Param("l0", rule="nonnegative", doc="rest length"),
    )

    def energy(self, x, v, p):
        l = np.linalg.norm(x[1] - x[0])
        return 0.5 * p["k"] * (l - p["l0"]) ** 2

    def gradient(self, x, v, p):
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        g = p["k"] * (l - p["l0"]) * d / l  # dU/dx of particle 2
        return np.array([-g, g])

    def hess_x(self, x, v, p):
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        n = d / l
        nn = np.outer(n, n)
        B = p["k"] * (nn + (l - p["l0"]) / l * (np.eye(2) - nn))
        return np.block([[B, -B], [-B, B]])


# "explicit-euler" instead would replace the built-in one
@fosssim.register_integrator("my-euler")
def my_euler(system, x, v, dt):
    """Explicit Euler. x, v: flat, particle i at [2i, 2i+1]."""
    F = system.force(x, v)  # -dU/dx; fixed particles feel none
    x_new = x + dt * v  # positions move with the old velocity
    v_new = v + dt * F / system.m  # system.m: each mass twice
    return x_new, v_new
