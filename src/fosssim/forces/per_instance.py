"""Forces written one instance at a time, batched by the library.

The course's C++ has every force compute its energy, gradient and Hessians for
one instance (``addEnergyToTotal``, ``addGradEToTotal``, ``addHessXToTotal``,
``addHessVToTotal``). :class:`InstanceForce` lets a force be written that way in
Python: a subclass writes the four quantities of ONE instance, on the few
particles it touches, and the class gathers those particles' positions and
velocities, calls the subclass once per instance, checks each result, and
scatters the results into the batched :class:`~fosssim.forces.base.Force`
interface (``energy``, ``add_gradient``, ``add_hess_x``, ``add_hess_v``) that
the integrators use::

    @fosssim.register_force
    class MySpring(fosssim.InstanceForce):
        xml_name = "springforce"
        params = (fosssim.Param("edge", kind="edge"), fosssim.Param("k", rule="nonnegative"),
                  fosssim.Param("l0", rule="nonnegative"),
                  fosssim.Param("b", default=0.0, rule="nonnegative"))

        def energy(self, x, v, p):           # x, v: (2, 2), the edge's two particles
            l = np.linalg.norm(x[1] - x[0])
            return 0.5 * p["k"] * (l - p["l0"]) ** 2

        def gradient(self, x, v, p): ...     # (2, 2) or (4,): dU/dx of the two particles
        def hess_x(self, x, v, p): ...       # (4, 4): d2U/dx2
        def hess_v(self, x, v, p): ...       # (4, 4): -dF/dv

A result of the wrong shape, or with a NaN or infinity in it, raises
:class:`ForceResultError` naming the force, the instance, the method and the
shapes expected and got.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from fosssim.forces.base import FloatArray, Force, Instances, IntArray, Param
from fosssim.sparse import Scatter, Triplets, local_pattern, particle_dofs

if TYPE_CHECKING:
    from fosssim.system import System

__all__ = ["InstanceForce", "ForceResultError"]

# The per-instance methods a subclass may write, with the arguments they take.
_PER_INSTANCE = ("energy", "gradient", "hess_x", "hess_v")
_FLAGS = {"energy": "has_energy", "hess_x": "has_hess_x", "hess_v": "has_hess_v"}


class ForceResultError(ValueError):
    """A per-instance method returned something unusable (wrong shape, NaN, infinity...).

    ``force`` is the force's XML name, ``instance`` the instance's number within
    its type (from 0, in file order), ``method`` the method that returned it
    ("energy", "gradient", "hess_x", "hess_v" or "particles"), ``expected`` and
    ``got`` what was expected and what came back, in words (shapes included).
    """

    def __init__(self, force: str, instance: int, method: str, expected: str, got: str):
        self.force = force
        self.instance = instance
        self.method = method
        self.expected = expected
        self.got = got
        args = "p, system" if method == "particles" else "x, v, p"
        super().__init__(f"{force} instance {instance}: {method}({args}) returned {got}; "
                         f"expected {expected}")


@dataclass
class _Group:
    """Instances touching the same number k of particles, batched together.

    ``members`` (K,) are their positions in the force's instance list, ``idx``
    (K, k) their particles, ``dofs`` (K, 2k) their degrees of freedom.
    """

    members: IntArray
    idx: IntArray
    params: list[Mapping[str, Any]]
    dofs: IntArray
    scatter: Scatter
    _pattern: tuple[IntArray, IntArray] | None = field(default=None, repr=False)

    @property
    def k(self) -> int:
        return int(self.idx.shape[1])

    @property
    def pattern(self) -> tuple[IntArray, IntArray]:
        """Rows and columns of the (K, 2k, 2k) local Hessians: the same arrays at every step,
        so the implicit integrators' assembly keeps its cached sparse pattern."""
        if self._pattern is None:
            self._pattern = local_pattern(self.dofs)
        return self._pattern


class InstanceForce(Force):
    """Base class of a force written for ONE instance at a time.

    A subclass sets ``xml_name`` and ``params`` (as for :class:`Force`; ``order``
    too where the order among force types matters) and writes, for one instance,
    in the course's names (units: length L, mass M, time T):

    ``energy(self, x, v, p) -> float``
        The potential energy U of this instance (M L^2 / T^2). Optional: a force
        without it (damping) has no energy, and ``has_energy`` is False.
    ``gradient(self, x, v, p) -> array (k, 2) or (2k,)``
        dU/dx of the instance's particles (M L / T^2; the force is -gradient).
        Required. A dissipative force writes -F here too.
    ``hess_x(self, x, v, p) -> array (2k, 2k)``
        d2U/dx2 = -dF/dx (M / T^2). Optional: missing means zero, and
        ``has_hess_x`` is False.
    ``hess_v(self, x, v, p) -> array (2k, 2k)``
        -dF/dv (M / T). Optional: missing means zero, and ``has_hess_v`` is False.

    Arguments: ``x`` and ``v`` are float64 arrays of shape (k, 2), row a the
    position (L) and velocity (L / T) of the instance's a-th particle; ``p`` is a
    read-only mapping of the instance's parameters by name (``p["k"]``), numbers
    converted to their declared kind (int for particles, edges and ints, float
    otherwise) and defaults filled in. Rows and columns of the Hessians run over
    [x_0, y_0, x_1, y_1, ...] of the same particles in the same order. The
    arrays are fresh copies: writing into them changes nothing else.

    Which particles an instance touches (its k rows, in order) comes from its
    parameters: each Param of kind "particle" gives that particle, each of kind
    "edge" the edge's two ends, in the order ``params`` declares them. A force
    with neither acts on every particle (k = N). Override
    ``particles(self, p, system) -> sequence of int`` to choose otherwise; it
    is called once per instance when the force is built (topology is fixed).

    ``self.system`` is the System the force belongs to (``self.system.m[2 * i]`` is
    particle i's mass, ``self.system.x0`` the scene's positions); ``self.count``
    the number of instances, ``self.instance_params[m]`` the parameters of the m-th.

    The Hessians are used as written (not symmetrized): where they are exactly
    symmetric the implicit integrators factor A by LDL^T, otherwise by LU.

    ``has_energy``, ``has_hess_x`` and ``has_hess_v`` follow from which methods
    the subclass writes; they need not (and must not contradict it if they) be set.
    """

    # The per-instance energy written by the subclass as ``energy(x, v, p)`` is kept
    # here; ``energy`` itself stays the batched interface (see __init_subclass__).
    _instance_energy: ClassVar[Callable[..., Any] | None] = None

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        own = cls.__dict__
        for name in _PER_INSTANCE:
            if name in own:
                _check_arguments(cls, name, own[name], ("x", "v", "p"))
        if "particles" in own:
            _check_arguments(cls, "particles", own["particles"], ("p", "system"))
        if "energy" in own:
            # The batched interface and the course's per-instance method share the name
            # ``energy``: keep the subclass's under another name, and let ``energy``
            # dispatch on its arguments, (x, v) batched or (x, v, p) one instance.
            cls._instance_energy = own["energy"]
            cls.energy = InstanceForce.energy  # type: ignore[method-assign]
        defined = {
            "energy": cls._instance_energy is not None,
            "hess_x": cls.hess_x is not InstanceForce.hess_x,
            "hess_v": cls.hess_v is not InstanceForce.hess_v,
        }
        for method, flag in _FLAGS.items():
            if flag in own and bool(own[flag]) != defined[method]:
                state = "defines" if defined[method] else "does not define"
                raise TypeError(f"{cls.__name__} sets {flag} = {own[flag]!r} but {state} "
                                f"{method}(x, v, p); remove {flag}: it follows from the methods")
            setattr(cls, flag, defined[method])
        if cls.xml_name and cls.gradient is InstanceForce.gradient:
            raise TypeError(f"{cls.__name__} ({cls.xml_name}) must define gradient(self, x, v, p) "
                            "-> dU/dx of the instance's particles, shape (k, 2)")

    def __init__(self, instances: Instances, system: System):
        super().__init__(instances, system)
        self.system = system  # for the per-instance methods: masses self.system.m[2 * i], ...
        self.size = 2 * system.n
        self.instance_params: list[Mapping[str, Any]] = [
            MappingProxyType(self._complete(raw, system)) for raw in _rows(instances)]
        self.count = len(self.instance_params)
        # Each instance's number within its type, for messages. A single-instance copy
        # (as the derivative check makes) sets it to the instance's number in the scene.
        self.instance_index: IntArray = np.arange(self.count, dtype=np.int64)
        self._particles: list[IntArray] = [self._particles_of(m, p, system)
                                           for m, p in enumerate(self.instance_params)]
        self._groups = self._make_groups(system.n)

    # --- what a subclass writes (one instance) ------------------------------------
    def gradient(self, x: FloatArray, v: FloatArray, p: Mapping[str, Any]) -> ArrayLike:
        """dU/dx of this instance's k particles: shape (k, 2) or (2k,). Required."""
        raise NotImplementedError(f"{type(self).__name__} must define gradient(self, x, v, p)")

    def hess_x(self, x: FloatArray, v: FloatArray, p: Mapping[str, Any]) -> ArrayLike:
        """d2U/dx2 of this instance: shape (2k, 2k). Optional (missing: zero)."""
        raise NotImplementedError

    def hess_v(self, x: FloatArray, v: FloatArray, p: Mapping[str, Any]) -> ArrayLike:
        """-dF/dv of this instance: shape (2k, 2k). Optional (missing: zero)."""
        raise NotImplementedError

    def particles(self, p: Mapping[str, Any], system: System) -> ArrayLike:
        """The particles this instance touches, in the order of the rows of x and v.

        Default: each "particle" parameter, then each "edge" parameter's two ends,
        in the order ``params`` declares them; every particle if there are none.
        """
        out: list[int] = []
        for par in self.params:
            if par.kind == "particle":
                out.append(int(p[par.name]))
            elif par.kind == "edge":
                out.extend(int(i) for i in system.edges[int(p[par.name])])
        return out if out else np.arange(system.n)

    # --- the batched Force interface ----------------------------------------------
    def energy(self, x: FloatArray, v: FloatArray,  # type: ignore[override]
               p: Mapping[str, Any] | None = None) -> float:
        """Batched: ``energy(x, v)``, x and v (2N,), the sum over all instances.

        With ``p``: the subclass's own ``energy(x, v, p)`` of one instance.
        """
        if p is not None:
            if self._instance_energy is None:
                raise NotImplementedError(f"{type(self).__name__} defines no energy(x, v, p)")
            return self._instance_energy(x, v, p)  # type: ignore[no-any-return]
        if self._instance_energy is None:
            return 0.0
        total = 0.0
        for g in self._groups:
            total += float(np.sum(self._evaluate(g, "energy", x, v)))
        return total

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        for g in self._groups:
            grad += g.scatter(self._evaluate(g, "gradient", x, v))

    def add_hess_x(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
        if self.has_hess_x:
            for g in self._groups:
                H.add(*g.pattern, self._evaluate(g, "hess_x", x, v))

    def add_hess_v(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
        if self.has_hess_v:
            for g in self._groups:
                H.add(*g.pattern, self._evaluate(g, "hess_v", x, v))

    def instance_particles(self, m: int) -> IntArray:
        """The particles instance m (position in this object, from 0) touches, shape (k,)."""
        return self._particles[m]

    # --- batching -----------------------------------------------------------------
    def _evaluate(self, g: _Group, method: str, x: FloatArray, v: FloatArray) -> FloatArray:
        """``method`` of every instance of group g: (K,) energies, (K, 2k) gradients or
        (K, 2k, 2k) Hessians, each result checked."""
        K, k = len(g.members), g.k
        d = 2 * k
        # One gather for the whole group; the per-instance call is the only Python loop.
        xs = np.take(x.reshape(-1, 2), g.idx, axis=0)
        vs = np.take(v.reshape(-1, 2), g.idx, axis=0)
        fn = self._instance_energy.__get__(self) if method == "energy" else getattr(self, method)
        shapes: tuple[tuple[int, ...], ...]
        if method == "energy":
            shapes, out = ((),), np.empty(K)
        elif method == "gradient":
            shapes, out = ((k, 2), (d,)), np.empty((K, d))
        else:
            shapes, out = ((d, d),), np.empty((K, d, d))
        params = g.params
        for m in range(K):
            out[m] = self._shaped(fn(xs[m], vs[m], params[m]), shapes, g, m, method)
        if not np.isfinite(out).all():
            self._raise_not_finite(out, g, method)
        return out

    def _shaped(self, result: Any, shapes: tuple[tuple[int, ...], ...], g: _Group, m: int,
                method: str) -> FloatArray:
        """``result`` as a float64 array of the group's flat local shape, or ForceResultError."""
        try:
            a = np.asarray(result, dtype=np.float64)
        except (TypeError, ValueError):
            raise self._error(g, m, method, shapes, _describe(result)) from None
        if a.shape not in shapes:
            raise self._error(g, m, method, shapes, _describe(result, a))
        return a.reshape(-1) if method == "gradient" else a

    def _error(self, g: _Group, m: int, method: str, shapes: tuple[tuple[int, ...], ...],
               got: str) -> ForceResultError:
        if shapes == ((),):
            expected = "a number (shape ())"
        else:
            expected = "an array of shape " + " or ".join(str(s) for s in shapes)
            expected += f" ({g.k} particle{'s' if g.k != 1 else ''})"
        return ForceResultError(self.xml_name, int(self.instance_index[g.members[m]]), method,
                                expected, got)

    def _raise_not_finite(self, out: FloatArray, g: _Group, method: str) -> None:
        bad = ~np.isfinite(out.reshape(len(out), -1))
        m = int(np.flatnonzero(bad.any(axis=1))[0])
        e = int(np.flatnonzero(bad[m])[0])
        value = out.reshape(len(out), -1)[m, e]
        if method == "energy":
            where, shape = "", "()"
        elif method == "gradient":
            where, shape = f" at entry {e} (particle {e // 2}, {'xy'[e % 2]})", f"({g.k}, 2)"
        else:
            d = 2 * g.k
            where, shape = f" at row {e // d}, column {e % d}", f"({d}, {d})"
        raise ForceResultError(self.xml_name, int(self.instance_index[g.members[m]]), method,
                               f"finite numbers of shape {shape}", f"{value}{where}")

    # --- construction -------------------------------------------------------------
    def _complete(self, raw: Mapping[str, Any], system: System) -> dict[str, Any]:
        """An instance's parameters with declared defaults filled in and numbers of their kind."""
        out = dict(raw)
        declared: dict[str, Param] = {par.name: par for par in self.params}
        for par in self.params:
            if par.name not in out and par.default is not None:
                if callable(par.default):
                    if system.scene is None:
                        continue
                    value = par.default(out, system.scene)
                    if value is None:
                        continue
                    out[par.name] = value
                else:
                    out[par.name] = par.default
        for name, value in out.items():
            par = declared.get(name)
            if par is not None and isinstance(value, (int, float, np.number, np.bool_)):
                out[name] = _as_kind(value, par)
        return out

    def _particles_of(self, m: int, p: Mapping[str, Any], system: System) -> IntArray:
        """The particles of instance m as an int64 array (k,), checked."""
        result = self.particles(p, system)
        expected = f"particle indices in 0..{system.n - 1}, shape (k,) with k >= 1"
        try:
            a = np.asarray(result)
        except (TypeError, ValueError):
            a = None
        if a is None or a.ndim != 1 or a.size == 0 or not (
                np.issubdtype(a.dtype, np.integer)
                or (np.issubdtype(a.dtype, np.floating) and np.all(a == np.round(a)))):
            raise ForceResultError(self.xml_name, m, "particles", expected, _describe(result, a))
        idx = a.astype(np.int64)
        if idx.min() < 0 or idx.max() >= system.n:
            raise ForceResultError(self.xml_name, m, "particles", expected,
                                   f"particle {int(idx[(idx < 0) | (idx >= system.n)][0])}")
        return idx

    def _make_groups(self, n: int) -> list[_Group]:
        sizes = sorted({len(idx) for idx in self._particles})
        groups = []
        for k in sizes:
            members = np.array([m for m, idx in enumerate(self._particles) if len(idx) == k],
                               dtype=np.int64)
            idx = np.stack([self._particles[m] for m in members]).reshape(len(members), k)
            dofs = particle_dofs(*idx.T)
            groups.append(_Group(members=members, idx=idx,
                                 params=[self.instance_params[m] for m in members],
                                 dofs=dofs, scatter=Scatter.local(dofs, 2 * n)))
        return groups


def _rows(instances: Instances) -> list[Mapping[str, Any]]:
    """Instances as one mapping each, whether given as rows (dicts) or columns (arrays)."""
    if isinstance(instances, Mapping):
        cols = {name: np.asarray(col).reshape(-1) for name, col in instances.items()}
        count = len(next(iter(cols.values()))) if cols else 0
        return [{name: col[m].item() for name, col in cols.items()} for m in range(count)]
    return list(instances)


def _as_kind(value: Any, par: Param) -> int | float | bool:
    if par.kind in ("particle", "edge", "int"):
        return int(value)
    if par.kind == "bool":
        return bool(value)
    return float(value)


def _describe(result: Any, a: np.ndarray | None = None) -> str:
    """What a method returned, in words, for messages."""
    if result is None:
        return "None"
    if a is None:
        return f"a {type(result).__name__}, not numbers"
    return f"shape {a.shape}" if a.shape else f"a number ({a.item()!r})"


def _check_arguments(cls: type, name: str, fn: Any, args: Sequence[str]) -> None:
    """TypeError at class creation when a per-instance method cannot take ``args``."""
    if isinstance(fn, (staticmethod, classmethod)) or not callable(fn):
        raise TypeError(f"{cls.__name__}.{name} must be a method {name}(self, "
                        f"{', '.join(args)})")
    try:
        inspect.signature(fn).bind(None, *args)
    except TypeError:
        raise TypeError(f"{cls.__name__}.{name} must take (self, {', '.join(args)}); it is "
                        f"{name}{inspect.signature(fn)}") from None
    except ValueError:  # no signature to read (a builtin): nothing to check
        pass
