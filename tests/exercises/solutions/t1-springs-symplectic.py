"""A correct solution of t1-springs-symplectic."""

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
        return 0.5 * p["k"] * (np.linalg.norm(x[1] - x[0]) - p["l0"]) ** 2

    def gradient(self, x, v, p):
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        n = d / l
        g = p["k"] * (l - p["l0"]) * n + p["b"] * np.dot(n, v[1] - v[0]) * n
        return np.array([-g, g])


@fosssim.register_force
class Drag(fosssim.InstanceForce):
    xml_name = "dragdamping"
    order = 4
    params = (Param("b", rule="nonnegative"),)

    def gradient(self, x, v, p):
        return p["b"] * v


@fosssim.register_force
class Gravitation(fosssim.InstanceForce):
    xml_name = "gravitationalforce"
    order = 2
    params = (Param("i", kind="particle"), Param("j", kind="particle"), Param("G"))

    def energy(self, x, v, p):
        m = self.system.m
        return -p["G"] * m[2 * p["i"]] * m[2 * p["j"]] / np.linalg.norm(x[1] - x[0])

    def gradient(self, x, v, p):
        m = self.system.m
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        g = p["G"] * m[2 * p["i"]] * m[2 * p["j"]] / l**2 * (d / l)
        return np.array([-g, g])


@fosssim.register_integrator("symplectic-euler", "forward-backward-euler")
def symplectic_euler(system, x, v, dt):
    v_new = v + dt * system.force(x, v) / system.m
    return x + dt * v_new, v_new
