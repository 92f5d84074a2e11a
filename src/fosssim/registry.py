"""Where forces and integrators are found, by the names scene files use.

Built-in forces and integrators register themselves when their modules are
imported; user code registers its own with the same decorators::

    @fosssim.register_force
    class MySpring(fosssim.Force):
        xml_name = "springforce"   # replaces the built-in one
        ...

    @fosssim.register_integrator("explicit-euler")
    def my_step(system, x, v, dt): ...

Registering a name that exists replaces it (that is how a student's code takes
the place of the reference implementation).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol, TypeVar

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from fosssim.forces.base import Force
    from fosssim.system import System

__all__ = [
    "IntegratorFn",
    "register_force",
    "register_integrator",
    "force_class",
    "force_names",
    "integrator",
    "integrator_names",
    "snapshot",
    "restore",
]

FloatArray = NDArray[np.float64]


class IntegratorFn(Protocol):
    """One time step: returns the new (x, v); must not modify its inputs."""

    def __call__(self, system: System, x: FloatArray, v: FloatArray,
                 dt: float) -> tuple[FloatArray, FloatArray]: ...


_forces: dict[str, type[Force]] = {}
_integrators: dict[str, IntegratorFn] = {}
_loaded = False

F = TypeVar("F", bound="type[Force]")


def _load_builtins() -> None:
    global _loaded
    if not _loaded:
        _loaded = True
        import fosssim.forces  # noqa: F401  (registers)
        import fosssim.integrators  # noqa: F401  (registers)


def register_force(cls: F) -> F:
    """Class decorator: make ``cls`` the force for the element ``cls.xml_name``."""
    if not cls.xml_name:
        raise ValueError(f"{cls.__name__} has no xml_name")
    _forces[cls.xml_name] = cls
    return cls


def register_integrator(*names: str) -> Callable[[IntegratorFn], IntegratorFn]:
    """Function decorator: make the function the integrator for each of ``names``."""
    if not names:
        raise ValueError("register_integrator needs at least one name")

    def deco(fn: IntegratorFn) -> IntegratorFn:
        for name in names:
            _integrators[name] = fn
        return fn

    return deco


def force_class(name: str) -> type[Force] | None:
    _load_builtins()
    return _forces.get(name)


def force_names() -> list[str]:
    _load_builtins()
    return sorted(_forces)


def integrator(name: str) -> IntegratorFn:
    _load_builtins()
    try:
        return _integrators[name]
    except KeyError:
        raise KeyError(f"unknown integrator '{name}'; expected one of "
                       + ", ".join(integrator_names())) from None


def integrator_names() -> list[str]:
    _load_builtins()
    return sorted(_integrators)


def snapshot() -> tuple[dict[str, type[Force]], dict[str, IntegratorFn]]:
    """The current registrations, to :func:`restore` after user code replaced some."""
    _load_builtins()
    return dict(_forces), dict(_integrators)


def restore(state: tuple[dict[str, type[Force]], dict[str, IntegratorFn]]) -> None:
    _forces.clear()
    _forces.update(state[0])
    _integrators.clear()
    _integrators.update(state[1])
