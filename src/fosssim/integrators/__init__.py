"""Built-in integrators. Each is ``step(system, x, v, dt) -> (x_new, v_new)``;
importing this package registers each under its XML name(s)."""

from fosssim.integrators.explicit_euler import explicit_euler
from fosssim.integrators.implicit_euler import NewtonDidNotConverge, implicit_euler
from fosssim.integrators.linearized_implicit_euler import linearized_implicit_euler
from fosssim.integrators.symplectic_euler import symplectic_euler

__all__ = [
    "explicit_euler",
    "symplectic_euler",
    "linearized_implicit_euler",
    "implicit_euler",
    "NewtonDidNotConverge",
]
