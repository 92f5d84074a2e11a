"""A correct solution of t1-implicit-euler."""

import numpy as np

import fosssim
from fosssim import Param
from fosssim.sparse import Triplets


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

    def hess_x(self, x, v, p):
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        n = d / l
        P = np.eye(2) - np.outer(n, n)
        dv = v[1] - v[0]
        B = p["k"] * (np.outer(n, n) + (l - p["l0"]) / l * P)
        B = B + p["b"] / l * (np.outer(n, dv) + np.dot(n, dv) * np.eye(2)) @ P
        return np.block([[B, -B], [-B, B]])

    def hess_v(self, x, v, p):
        n = (x[1] - x[0]) / np.linalg.norm(x[1] - x[0])
        B = p["b"] * np.outer(n, n)
        return np.block([[B, -B], [-B, B]])


def hessians(system, x, v):
    n = x.size
    Hx, Hv = Triplets(), Triplets()
    system.add_hess_x(x, v, Hx)
    system.add_hess_v(x, v, Hv)
    return Hx.to_coo(n).toarray(), Hv.to_coo(n).toarray()


def system_matrix(system, x, v, dt):
    Hx, Hv = hessians(system, x, v)
    A = np.diag(system.m) + dt * Hv + dt * dt * Hx
    f = system.fixed_dofs
    A[f, :] = 0.0
    A[:, f] = 0.0
    A[f, f] = 1.0
    return A


@fosssim.register_integrator("linearized-implicit-euler")
def linearized_implicit_euler(system, x, v, dt):
    xp = x + dt * v
    rhs = -dt * system.gradient(xp, v)
    rhs[system.fixed_dofs] = 0.0
    dv = np.linalg.solve(system_matrix(system, xp, v, dt), rhs)
    v_new = v + dv
    return x + dt * v_new, v_new


@fosssim.register_integrator("implicit-euler")
def implicit_euler(system, x, v, dt):
    dv = np.zeros_like(v)
    for _ in range(100):
        xk, vk = x + dt * (v + dv), v + dv
        rhs = -dt * system.gradient(xk, vk) - system.m * dv
        rhs[system.fixed_dofs] = 0.0
        delta = np.linalg.solve(system_matrix(system, xk, vk, dt), rhs)
        dv = dv + delta
        if np.linalg.norm(delta) < 1e-9:
            break
    v_new = v + dv
    return x + dt * v_new, v_new
