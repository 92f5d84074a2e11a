"""The catalogue: the forces and integrators a run can use, by the names scene files use.

A :class:`Catalogue` is passed to the code that needs one (``check(scene,
catalogue)``, ``System(scene, catalogue)``, ``Simulation(scene, catalogue)``,
the readers), never looked up in a process-wide table, so two runs in one
process (two tabs of the web app, a worker and the server) never see each
other's registrations.

Users register with the two decorators::

    @fosssim.register_force
    class MySpring(fosssim.Force):
        xml_name = "springforce"   # replaces the built-in one
        ...

    @fosssim.register_integrator("explicit-euler")
    def my_step(system, x, v, dt): ...

A decorator adds to the catalogue being loaded (:meth:`Catalogue.load_module`,
which is how the sandbox's worker and ``fosssim run --code`` run a user's
module). Outside such a load, in a script that imports fosssim, it adds to the
process's *user layer*, which :func:`default` lays over the built-ins whenever
no catalogue is passed. Either way a user's registration wins over the built-in
of the same name, whatever the order of imports: the built-ins are a fixed list
(``fosssim.forces.BUILTIN_FORCES``, ``fosssim.integrators.BUILTIN_INTEGRATORS``),
not registrations that a later import could redo.
"""

from __future__ import annotations

import sys
import types
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from contextvars import ContextVar
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from fosssim.forces.base import Force
    from fosssim.system import System

__all__ = [
    "Catalogue",
    "IntegratorFn",
    "register_force",
    "register_integrator",
    "register_collision_hook",
    "default",
    "builtin",
    "user_layer",
]

FloatArray = NDArray[np.float64]


class IntegratorFn(Protocol):
    """One time step: returns the new (x, v); must not modify its inputs."""

    def __call__(self, system: System, x: FloatArray, v: FloatArray,
                 dt: float) -> tuple[FloatArray, FloatArray]: ...


F = TypeVar("F", bound="type[Force]")


class Catalogue:
    """Forces (classes by XML name) and integrators (functions by name)."""

    def __init__(self, forces: Mapping[str, type[Force]] | None = None,
                 integrators: Mapping[str, IntegratorFn] | None = None,
                 collision_hooks: Mapping[str, Callable[..., Any]] | None = None):
        self.forces: dict[str, type[Force]] = dict(forces or {})
        self.integrators: dict[str, IntegratorFn] = dict(integrators or {})
        # Per-contact pieces of collision handling a user replaced (collisions/hooks.py);
        # the built-ins are not entries: an empty dict is the built-in path.
        self.collision_hooks: dict[str, Callable[..., Any]] = dict(collision_hooks or {})

    # --- building ---------------------------------------------------------------
    @classmethod
    def builtin(cls) -> Catalogue:
        """A new catalogue of the built-in forces and integrators only."""
        from fosssim.forces import BUILTIN_FORCES
        from fosssim.integrators import BUILTIN_INTEGRATORS
        return cls({c.xml_name: c for c in BUILTIN_FORCES}, BUILTIN_INTEGRATORS)

    def copy(self) -> Catalogue:
        return Catalogue(self.forces, self.integrators, self.collision_hooks)

    def overlay(self, other: Catalogue) -> Catalogue:
        """A new catalogue: this one with ``other``'s entries added or replacing."""
        return Catalogue({**self.forces, **other.forces},
                         {**self.integrators, **other.integrators},
                         {**self.collision_hooks, **other.collision_hooks})

    def add_force(self, cls: type[Force]) -> None:
        from fosssim.forces.base import Force
        if not (isinstance(cls, type) and issubclass(cls, Force)):
            raise TypeError(f"register_force takes a subclass of fosssim.Force, got {cls!r}")
        from fosssim.scene import SCENE_ELEMENTS
        problems = cls.declaration_problems()
        if cls.xml_name in SCENE_ELEMENTS:
            problems.append(f"xml_name {cls.xml_name!r} is the name of a scene element that is "
                            "not a force; choose another")
        if problems:
            raise ValueError(f"force {cls.__name__}: " + "; ".join(problems))
        self.forces[cls.xml_name] = cls

    def add_integrator(self, fn: IntegratorFn, *names: str) -> None:
        if not callable(fn):
            raise TypeError(f"register_integrator decorates a function, got {fn!r}")
        for name in names:
            self.integrators[name] = fn

    def add_collision_hook(self, fn: Callable[..., Any], name: str) -> None:
        from fosssim.collisions.hooks import check_hook_name
        check_hook_name(name)
        if not callable(fn):
            raise TypeError(f"register_collision_hook decorates a function, got {fn!r}")
        self.collision_hooks[name] = fn

    def with_described(self, descriptions: Sequence[Mapping[str, Any]]) -> Catalogue:
        """A copy that also knows force types only by their description (``Force.describe()``).

        Used where a type's code lives elsewhere (in a sandboxed worker): its declared
        parameters are read and checked here; it cannot be simulated here.
        """
        from fosssim.forces.described import described_force
        out = self.copy()
        for d in descriptions:
            if d["type"] not in out.forces:
                cls = described_force(d)
                problems = cls.declaration_problems()
                if problems:
                    raise ValueError(f"force type {d['type']!r}: " + "; ".join(problems))
                out.forces[d["type"]] = cls
        return out

    # --- looking up -------------------------------------------------------------
    def force_class(self, name: str) -> type[Force] | None:
        return self.forces.get(name)

    def force_names(self) -> list[str]:
        return sorted(self.forces)

    def integrator(self, name: str) -> IntegratorFn:
        try:
            return self.integrators[name]
        except KeyError:
            raise KeyError(f"unknown integrator '{name}'; expected one of "
                           + ", ".join(self.integrator_names())) from None

    def integrator_names(self) -> list[str]:
        return sorted(self.integrators)

    def describe_forces(self) -> list[dict[str, Any]]:
        """``Force.describe()`` of every force type, by name: what the builder's forms need."""
        return [self.forces[n].describe() for n in self.force_names()]

    # --- users' modules ---------------------------------------------------------
    @contextmanager
    def collecting(self) -> Iterator[Catalogue]:
        """While inside, ``register_force`` / ``register_integrator`` add to this catalogue."""
        token = _collecting.set(self)
        try:
            yield self
        finally:
            _collecting.reset(token)

    def load_module(self, source: str, filename: str = "user.py",
                    module_name: str = "fosssim_user") -> types.ModuleType:
        """Run ``source`` as a module whose registrations land in this catalogue.

        Exceptions of the module (SyntaxError included) propagate; the caller
        decides how to tell them (``fosssim.usercode`` cuts tracebacks to the
        user's lines). The module is registered in ``sys.modules`` so that its
        classes pickle and its dataclasses work, and its source in ``linecache``
        so that tracebacks show its lines.
        """
        import linecache
        code = compile(source, filename, "exec", dont_inherit=True)
        module = types.ModuleType(module_name)
        module.__file__ = filename
        linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
        sys.modules[module_name] = module
        with self.collecting():
            exec(code, module.__dict__)
        return module


_collecting: ContextVar[Catalogue | None] = ContextVar("fosssim_collecting", default=None)
_user = Catalogue()
_builtin: Catalogue | None = None


def builtin() -> Catalogue:
    """The built-ins, shared read-only (use ``Catalogue.builtin()`` for one to change)."""
    global _builtin
    if _builtin is None:
        _builtin = Catalogue.builtin()
    return _builtin


def user_layer() -> Catalogue:
    """What this process's scripts registered outside any catalogue being loaded."""
    return _user


def default() -> Catalogue:
    """The catalogue of code that passes none: the built-ins under the user layer."""
    if not _user.forces and not _user.integrators and not _user.collision_hooks:
        return builtin()
    return builtin().overlay(_user)


def _target() -> Catalogue:
    return _collecting.get() or _user


def register_force(cls: F) -> F:
    """Class decorator: make ``cls`` the force for the element ``cls.xml_name``."""
    _target().add_force(cls)
    return cls


def register_integrator(*names: str) -> Callable[[IntegratorFn], IntegratorFn]:
    """Function decorator: make the function the integrator for each of ``names``."""
    if not names or not all(isinstance(n, str) and n for n in names):
        raise ValueError("register_integrator needs the integrator's name(s), e.g. "
                         "@register_integrator(\"explicit-euler\")")

    def deco(fn: IntegratorFn) -> IntegratorFn:
        _target().add_integrator(fn, *names)
        return fn

    return deco


def register_collision_hook(name: str) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Function decorator: make the function the collision hook ``name``, one of
    ``fosssim.collisions.hooks.HOOK_NAMES`` (e.g. "particle-halfplane-response")."""
    from fosssim.collisions.hooks import check_hook_name
    check_hook_name(name)

    def deco(fn: Callable[..., Any]) -> Callable[..., Any]:
        _target().add_collision_hook(fn, name)
        return fn

    return deco
