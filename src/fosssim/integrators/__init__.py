"""Built-in integrators. Each is ``step(system, x, v, dt) -> (x_new, v_new)``;
``BUILTIN_INTEGRATORS`` names them as scene files do (``Catalogue.builtin()``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from fosssim.integrators.explicit_euler import explicit_euler
from fosssim.integrators.implicit_euler import NewtonDidNotConverge, implicit_euler
from fosssim.integrators.linearized_implicit_euler import linearized_implicit_euler
from fosssim.integrators.symplectic_euler import symplectic_euler

if TYPE_CHECKING:
    from fosssim.catalogue import IntegratorFn

BUILTIN_INTEGRATORS: dict[str, IntegratorFn] = {
    "explicit-euler": explicit_euler,
    "symplectic-euler": symplectic_euler,
    "forward-backward-euler": symplectic_euler,
    "linearized-implicit-euler": linearized_implicit_euler,
    "implicit-euler": implicit_euler,
}

__all__ = [
    "BUILTIN_INTEGRATORS",
    "explicit_euler",
    "symplectic_euler",
    "linearized_implicit_euler",
    "implicit_euler",
    "NewtonDidNotConverge",
]
