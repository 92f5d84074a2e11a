"""The spring's Hessians and the two implicit integrators: fill in the parts marked below."""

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
        return 0.0  # optional: U, for the energy plot (not checked)

    def gradient(self, x, v, p):
        raise NotImplementedError("paste your Spring.gradient from the previous exercise")

    def hess_x(self, x, v, p):
        # d2U/dx2 of the two particles, shape (4, 4)
        raise NotImplementedError("fill in Spring.hess_x")

    def hess_v(self, x, v, p):
        # -dF/dv of the two particles, shape (4, 4)
        raise NotImplementedError("fill in Spring.hess_v")


def hessians(system, x, v):
    """Dense d2U/dx2 and -dF/dv of all the scene's forces at (x, v), each (2N, 2N)."""
    n = x.size
    Hx, Hv = Triplets(), Triplets()
    system.add_hess_x(x, v, Hx)
    system.add_hess_v(x, v, Hv)
    return Hx.to_coo(n).toarray(), Hv.to_coo(n).toarray()


@fosssim.register_integrator("linearized-implicit-euler")
def linearized_implicit_euler(system, x, v, dt):
    """One step; x, v flat (particle i at [2i, 2i+1]). Returns (x_new, v_new)."""
    raise NotImplementedError("fill in linearized_implicit_euler")


@fosssim.register_integrator("implicit-euler")
def implicit_euler(system, x, v, dt):
    """One step by Newton's method, to |delta| < 1e-9. Returns (x_new, v_new)."""
    raise NotImplementedError("fill in implicit_euler")
