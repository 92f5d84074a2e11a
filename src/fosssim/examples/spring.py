"""A spring force written one spring at a time (fosssim.InstanceForce), as in the course.

With xml_name "springforce" it takes the place of the built-in spring in every scene
(the scene's <springforce edge= k= l0= b=> elements), and matches it to round-off:
the energy, its gradient and both Hessians, with the damping b along the spring.
x and v are the (2, 2) positions and velocities of the edge's two particles.
"""

import numpy as np

import fosssim
from fosssim import Param


@fosssim.register_force
class Spring(fosssim.InstanceForce):
    """U = k/2 (l - l0)^2 along an edge, and a damper b on the rate of stretch."""

    xml_name = "springforce"
    params = (Param("edge", kind="edge"), Param("k", rule="nonnegative"),
              Param("l0", rule="nonnegative"), Param("b", default=0.0, rule="nonnegative"))

    def energy(self, x, v, p):
        return 0.5 * p["k"] * (np.linalg.norm(x[1] - x[0]) - p["l0"]) ** 2

    def gradient(self, x, v, p):
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        n = d / l
        # elastic part, and the damper: b (n . (v1 - v0)) n
        g = p["k"] * (l - p["l0"]) * n + p["b"] * np.dot(n, v[1] - v[0]) * n
        return np.array([-g, g])

    def hess_x(self, x, v, p):
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        n = d / l
        P = np.eye(2) - np.outer(n, n)
        B = p["k"] * (np.outer(n, n) + (l - p["l0"]) / l * P)
        # the damper's force changes with the direction n too
        dv = v[1] - v[0]
        B = B + p["b"] / l * (np.outer(n, dv) @ P + np.dot(n, dv) * P)
        return np.block([[B, -B], [-B, B]])

    def hess_v(self, x, v, p):
        n = (x[1] - x[0]) / np.linalg.norm(x[1] - x[0])
        B = p["b"] * np.outer(n, n)
        return np.block([[B, -B], [-B, B]])
