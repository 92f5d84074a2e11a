"""Check derivatives: central finite differences of every force of a System.

For each force type of a system (each entry of ``system.forces``), a bounded,
evenly spread sample of its instances is checked one instance at a time (a
single-instance copy of the force, built from the instance's parameters in the
scene), so that a wrong entry is traced to the instance it comes from:

- ``gradient`` against the energy: dU/dx_k ~ (U(x + h e_k) - U(x - h e_k)) / 2h,
  at v = 0 (the energy is a potential U(x); a dissipative part of the gradient,
  such as a spring's damping, has no energy and vanishes at rest);
- ``hess_x`` against the gradient: column k ~ (grad(x + h e_k, v) - grad(x - h e_k, v)) / 2h;
- ``hess_v`` against the gradient's derivative in v: ``add_hess_v`` adds -dF/dv,
  which is d(grad)/dv, so column k ~ (grad(x, v + h e_k) - grad(x, v - h e_k)) / 2h.

A quantity a force does not have (``has_energy``, ``has_hess_x``,
``has_hess_v`` False) is not checked, and the report says so. Forces that are
not made of the scene's instances (the penalty force of collisions, or any
force of a ``System.from_arrays`` system) are checked as a whole (instance 0).

Error of an entry: ``|got - expected| / max(|expected|, floor)``, where the
floor is 1e-3 of the largest magnitude of that quantity in that instance (so
entries that are exactly zero, or tiny beside the others, are judged on the
instance's scale) and at least the finite difference's round-off over ``tol``.
An entry is a problem when its error exceeds ``tol``.

Exceptions raised by a force's own code propagate unchanged.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from fosssim.forces.base import Force
from fosssim.forces.per_instance import InstanceForce
from fosssim.sparse import Triplets
from fosssim.system import System

__all__ = ["check_derivatives", "DerivativeReport", "DerivativeProblem"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Quantity = Literal["gradient", "hess_x", "hess_v"]

_EPS = float(np.finfo(np.float64).eps)
_SMALL = 1e-3  # entries below this fraction of an instance's largest are judged on that scale
_NOISE = 10.0  # round-off of a central difference: about _NOISE * eps * |f| / h
_WHOLE_DOFS = 4  # a force checked as a whole gets this many times max_dofs


@dataclass(frozen=True)
class DerivativeProblem:
    """One entry where a force's derivative disagrees with its finite difference.

    ``force``: the force type (XML name); ``instance``: its number within its type,
    from 0 in file order; ``row``, ``col``: degrees of freedom (particle = dof // 2,
    x if even, y if odd; ``col`` is None for the gradient); ``expected``: the finite
    difference; ``got``: what the force computed (gradient in M L / T^2, hess_x in
    M / T^2, hess_v in M / T); ``error``: |got - expected| / max(|expected|, floor)
    (see the module's docstring; infinite where either is not finite).
    Field for field the ``DerivativeProblem`` message of the web app's protocol.
    """

    force: str
    instance: int
    quantity: Quantity
    row: int
    col: int | None
    expected: float
    got: float
    error: float

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    def __str__(self) -> str:
        where = f"[{self.row}]" if self.col is None else f"[{self.row}, {self.col}]"
        return (f"{self.force} instance {self.instance}: {self.quantity}{where} = {self.got:.9g}, "
                f"finite difference {self.expected:.9g} (error {self.error:.2g})")


@dataclass
class DerivativeReport:
    """The result of :func:`check_derivatives`.

    ``ok``: no problem found; ``checked``: one human line per force type saying what
    was checked (and what was not, and why); ``problems``: the worst entries first,
    at most ``max_problems`` of them; ``found``: how many entries were wrong in all.
    """

    ok: bool
    checked: list[str]
    problems: list[DerivativeProblem]
    found: int = 0

    def as_dict(self) -> dict[str, Any]:
        """The fields of the web app's ``derivatives`` message (non-finite numbers as None)."""
        def finite(p: DerivativeProblem) -> dict[str, Any]:
            d = p.as_dict()
            for k in ("expected", "got", "error"):
                if not math.isfinite(d[k]):
                    d[k] = None
            return d
        return {"ok": self.ok, "checked": list(self.checked),
                "problems": [finite(p) for p in self.problems]}

    def __str__(self) -> str:
        lines = ["derivatives: " + ("ok" if self.ok else f"{self.found} wrong entries")]
        lines += ["  " + c for c in self.checked]
        lines += ["  " + str(p) for p in self.problems]
        if self.found > len(self.problems):
            lines.append(f"  ... and {self.found - len(self.problems)} more")
        return "\n".join(lines)


@dataclass
class _Settings:
    h: float
    tol: float
    max_instances: int
    max_dofs: int
    system_scale: float


@dataclass
class _Unit:
    """One thing checked: a single-instance copy of a force, or a whole force."""

    force: Force
    instance: int
    particles: IntArray | None  # those it touches, None: every particle
    max_dofs: int


@dataclass
class _Outcome:
    """What checking the units of one force type found."""

    problems: list[DerivativeProblem] = field(default_factory=list)
    dofs_total: int = 0
    dofs_checked: int = 0


def check_derivatives(system: System, x: FloatArray | None = None, v: FloatArray | None = None,
                      *, h: float = 1e-5, tol: float = 1e-4, max_instances: int = 32,
                      max_dofs: int = 24, max_problems: int = 50) -> DerivativeReport:
    """Central finite-difference checks of every force of ``system`` at the state (x, v).

    ``x``, ``v``: (2N,) positions (L) and velocities (L / T); default: the scene's
    initial state. ``h``: the step, relative: a degree of freedom moves by about
    ``h`` times the length scale of the instance's particles (their bounding box;
    a little more where positions are large beside it, against round-off);
    velocities by ``h`` times the larger of their magnitude and that length per
    second. ``tol``: the largest error accepted (see the module's docstring).
    ``max_instances``: at most this many instances of each type are checked, evenly
    spread over the file order; ``max_dofs``: at most this many of an instance's
    degrees of freedom are perturbed, evenly spread (a force on every particle has
    2N). ``max_problems``: at most this many problems are listed, the worst first.
    """
    if not (h > 0 and tol > 0 and max_instances >= 1 and max_dofs >= 1 and max_problems >= 0):
        raise ValueError("check_derivatives needs h > 0, tol > 0, max_instances >= 1, "
                         "max_dofs >= 1 and max_problems >= 0")
    x = _state(system.x0 if x is None else x, system, "x")
    v = _state(system.v0 if v is None else v, system, "v")
    settings = _Settings(h, tol, max_instances, max_dofs, _system_scale(x))
    groups = _scene_groups(system)
    names = [f.xml_name for f in system.forces]
    checked: list[str] = []
    problems: list[DerivativeProblem] = []
    for f in system.forces:
        params = groups.get(f.xml_name)
        splittable = (params is not None and names.count(f.xml_name) == 1
                      and getattr(f, "count", None) == len(params))
        if not (f.has_energy or f.has_hess_x or f.has_hess_v):
            units, total = [], len(params) if splittable and params else 0
        elif splittable and params:
            units, total = _instance_units(system, f, params, settings)
        else:
            units, total = [_Unit(f, 0, None, _WHOLE_DOFS * max_dofs)], 0
        outcome = _check_units(units, x, v, settings)
        checked.append(_summary(f, len(units), total, outcome))
        problems.extend(outcome.problems)
    problems.sort(key=lambda p: -p.error)
    return DerivativeReport(ok=not problems, checked=checked, problems=problems[:max_problems],
                            found=len(problems))


# --- which instances -------------------------------------------------------------
def _scene_groups(system: System) -> dict[str, list[Mapping[str, Any]]]:
    """The scene's force parameters by type, in file order: as System groups them."""
    groups: dict[str, list[Mapping[str, Any]]] = defaultdict(list)
    scene = getattr(system, "scene", None)
    if scene is not None:
        for spec in scene.forces:
            groups[spec.type].append(spec.params)
    return groups


def _instance_units(system: System, f: Force, params: Sequence[Mapping[str, Any]],
                    s: _Settings) -> tuple[list[_Unit], int]:
    """Single-instance copies of an evenly spread sample of f's instances, and their count."""
    units = []
    for k in _spread(len(params), s.max_instances):
        copy = type(f)([params[k]], system)
        if isinstance(copy, InstanceForce):
            copy.instance_index = np.array([k], dtype=np.int64)  # messages name the real instance
            particles: IntArray | None = copy.instance_particles(0)
        else:
            particles = _declared_particles(type(f), params[k], system)
        units.append(_Unit(copy, int(k), particles, s.max_dofs))
    return units, len(params)


def _declared_particles(cls: type[Force], p: Mapping[str, Any], system: System) -> IntArray | None:
    """Particles named by params of kind "particle" and "edge"; None (all) if there are none."""
    out: list[int] = []
    for par in cls.params:
        if par.name in p and par.kind == "particle":
            out.append(int(p[par.name]))
        elif par.name in p and par.kind == "edge":
            out.extend(int(i) for i in system.edges[int(p[par.name])])
    return np.array(out, dtype=np.int64) if out else None


def _spread(count: int, at_most: int) -> IntArray:
    """At most ``at_most`` indices of range(count), evenly spread, first and last included."""
    if count <= at_most:
        return np.arange(count, dtype=np.int64)
    return np.unique(np.linspace(0, count - 1, at_most).round().astype(np.int64))


# --- checking one force type -------------------------------------------------------
def _check_units(units: list[_Unit], x: FloatArray, v: FloatArray, s: _Settings) -> _Outcome:
    out = _Outcome()
    for u in units:
        _check_unit(u, x, v, s, out)
    return out


def _check_unit(u: _Unit, x: FloatArray, v: FloatArray, s: _Settings, out: _Outcome) -> None:
    """Every quantity the unit's force has, on a sample of its degrees of freedom."""
    f = u.force
    hx = _hessian(f.add_hess_x, x, v) if f.has_hess_x else None
    hv = _hessian(f.add_hess_v, x, v) if f.has_hess_v else None
    dofs = _touched_dofs(u, x, v, hx, hv)
    sample = dofs[_spread(len(dofs), u.max_dofs)]
    out.dofs_total = max(out.dofs_total, len(dofs))
    out.dofs_checked = max(out.dofs_checked, len(sample))
    length = _length_scale(x, dofs, s.system_scale)
    x_steps = _position_steps(x, sample, length, s.h)
    # Velocities have no scale of their own where they are all small: take the instance's
    # length per second then (the gradient is usually linear in v, so any step is exact).
    v_steps = np.full(len(sample), s.h * max(float(np.abs(v[dofs]).max(initial=0.0)), length))
    if f.has_energy:
        out.problems += _check_gradient(u, x, sample, x_steps, length, hx, s.tol)
    if hx is not None:
        out.problems += _check_hessian(u, "hess_x", hx, x, v, sample, x_steps, s.tol)
    if hv is not None:
        out.problems += _check_hessian(u, "hess_v", hv, x, v, sample, v_steps, s.tol)


def _touched_dofs(u: _Unit, x: FloatArray, v: FloatArray, hx: sp.csc_matrix | None,
                  hv: sp.csc_matrix | None) -> IntArray:
    """The degrees of freedom a unit acts on: its particles', and wherever its gradient or
    Hessians are non-zero (a force may reach beyond the particles its parameters name)."""
    n2 = len(x)
    if u.particles is None:
        return np.arange(n2, dtype=np.int64)
    parts = [2 * u.particles, 2 * u.particles + 1, np.flatnonzero(_gradient(u.force, x, v))]
    for H in (hx, hv):
        if H is not None:
            coo = H.tocoo()
            parts += [coo.row.astype(np.int64), coo.col.astype(np.int64)]
    return np.unique(np.concatenate(parts).astype(np.int64))


def _check_gradient(u: _Unit, x: FloatArray, sample: IntArray, steps: FloatArray,
                    length: float, hx: sp.csc_matrix | None, tol: float) -> list[DerivativeProblem]:
    """The gradient at rest against central differences of the energy."""
    f = u.force
    rest = np.zeros_like(x)
    got = _gradient(f, x, rest)[sample]
    e0 = f.energy(x, rest)
    expected = np.empty(len(sample))
    curvature = np.empty(len(sample))
    noise = np.empty(len(sample))
    for a, (k, hk) in enumerate(zip(sample, steps)):
        xp, xm = _moved(x, k, hk)
        ep, em = f.energy(xp, rest), f.energy(xm, rest)
        step = xp[k] - xm[k]  # the step as represented, not as asked
        expected[a] = (ep - em) / step
        curvature[a] = (ep - 2.0 * e0 + em) / (0.5 * step) ** 2
        noise[a] = _NOISE * _EPS * max(abs(e0), abs(ep), abs(em)) / (0.5 * step)
    # The gradient's own scale: its magnitude, or its change over the instance's size (a
    # spring at rest has gradient zero, computed to eps * k * length).
    stiffness = max(_finite_max(curvature), _finite_max(np.abs(hx.data)) if hx is not None else 0.0)
    scale = max(_finite_max(got), _finite_max(expected), stiffness * length)
    noise += _NOISE * _EPS * stiffness * np.maximum(length, np.abs(x[sample]))
    err = _errors(got, expected, np.maximum(_SMALL * scale, noise / tol))
    bad = np.flatnonzero(err > tol)
    return [DerivativeProblem(f.xml_name, u.instance, "gradient", int(sample[a]), None,
                              float(expected[a]), float(got[a]), float(err[a])) for a in bad]


def _check_hessian(u: _Unit, quantity: Quantity, H: sp.csc_matrix, x: FloatArray, v: FloatArray,
                   sample: IntArray, steps: FloatArray, tol: float) -> list[DerivativeProblem]:
    """Columns of a Hessian against central differences of the gradient in x or in v."""
    f = u.force
    in_v = quantity == "hess_v"
    cols: list[tuple[int, FloatArray, FloatArray, float]] = []
    for k, hk in zip(sample, steps):
        if in_v:
            vp, vm = _moved(v, k, hk)
            gp, gm, step = _gradient(f, x, vp), _gradient(f, x, vm), vp[k] - vm[k]
        else:
            xp, xm = _moved(x, k, hk)
            gp, gm, step = _gradient(f, xp, v), _gradient(f, xm, v), xp[k] - xm[k]
        noise = _NOISE * _EPS * max(_finite_max(gp), _finite_max(gm)) / (0.5 * step)
        cols.append((int(k), (gp - gm) / step, H[:, int(k)].toarray().ravel(), noise))
    scale = max((max(_finite_max(e), _finite_max(g)) for _, e, g, _ in cols), default=0.0)
    out = []
    for k, expected, got, noise in cols:
        rows = np.flatnonzero((expected != 0) | (got != 0))
        err = _errors(got[rows], expected[rows], max(_SMALL * scale, noise / tol))
        for a in np.flatnonzero(err > tol):
            r = int(rows[a])
            out.append(DerivativeProblem(f.xml_name, u.instance, quantity, r, k,
                                         float(expected[r]), float(got[r]), float(err[a])))
    return out


def _errors(got: FloatArray, expected: FloatArray, floor: FloatArray | float) -> FloatArray:
    """|got - expected| / max(|expected|, floor); infinite where either is not finite."""
    denom = np.maximum(np.maximum(np.abs(expected), floor), np.finfo(np.float64).tiny)
    with np.errstate(over="ignore", invalid="ignore"):
        err = np.abs(got - expected) / denom
    return np.where(np.isfinite(got) & np.isfinite(expected), err, math.inf)


# --- evaluating ----------------------------------------------------------------------
def _gradient(f: Force, x: FloatArray, v: FloatArray) -> FloatArray:
    grad = np.zeros(len(x))
    f.add_gradient(x, v, grad)
    return grad


def _hessian(add: Callable[[FloatArray, FloatArray, Triplets], None], x: FloatArray,
             v: FloatArray) -> sp.csc_matrix:
    """A Hessian (add_hess_x or add_hess_v) as a sparse (2N, 2N) matrix, duplicates summed."""
    H = Triplets()
    add(x, v, H)
    return H.to_coo(len(x)).tocsc()


def _moved(z: FloatArray, k: int, step: float) -> tuple[FloatArray, FloatArray]:
    zp, zm = z.copy(), z.copy()
    zp[k] += step
    zm[k] -= step
    return zp, zm


# --- scales ----------------------------------------------------------------------------
def _system_scale(x: FloatArray) -> float:
    """The diagonal of all particles' bounding box (L); 1 where they all coincide."""
    X = x.reshape(-1, 2)
    if len(X) == 0:
        return 1.0
    d = float(np.linalg.norm(X.max(axis=0) - X.min(axis=0)))
    return d if d > 0 and math.isfinite(d) else 1.0


def _length_scale(x: FloatArray, dofs: IntArray, system_scale: float) -> float:
    """The diagonal of the bounding box of the particles of ``dofs``; the system's where
    they coincide (one particle)."""
    X = x.reshape(-1, 2)[np.unique(dofs // 2)]
    if len(X) == 0:
        return system_scale
    d = float(np.linalg.norm(X.max(axis=0) - X.min(axis=0)))
    return d if d > 1e-8 * system_scale and math.isfinite(d) else system_scale


def _position_steps(x: FloatArray, sample: IntArray, length: float, h: float) -> FloatArray:
    """Steps h L^(2/3) max(|x_k|, L)^(1/3): h L where positions are no larger than the
    instance, and larger where they are (a far-off instance loses digits in x_j - x_i: the
    step balancing that round-off against the truncation error grows as |x_k|^(1/3))."""
    return h * length ** (2 / 3) * np.maximum(np.abs(x[sample]), length) ** (1 / 3)


def _finite_max(a: FloatArray) -> float:
    a = np.abs(np.asarray(a, dtype=np.float64))
    a = a[np.isfinite(a)]
    return float(a.max()) if a.size else 0.0


def _state(z: FloatArray, system: System, name: str) -> FloatArray:
    z = np.asarray(z, dtype=np.float64)
    if z.shape != (2 * system.n,):
        raise ValueError(f"{name} must have shape ({2 * system.n},) for {system.n} particles, "
                         f"got {z.shape}")
    return z


# --- the report's lines -----------------------------------------------------------------
def _summary(f: Force, units: int, total: int, outcome: _Outcome) -> str:
    """E.g. "springforce: 12 of 12 instances: gradient, hess_x, hess_v"."""
    done = [q for q, has in (("gradient", f.has_energy), ("hess_x", f.has_hess_x),
                             ("hess_v", f.has_hess_v)) if has]
    notes = [note for note, missing in (("no energy: gradient not checked", not f.has_energy),
                                        ("no hess_x", not f.has_hess_x),
                                        ("no hess_v", not f.has_hess_v)) if missing]
    tail = f" ({'; '.join(notes)})" if notes else ""
    if not done:
        count = f"{total} instances" if total else "as a whole"
        return f"{f.xml_name}: {count}, nothing to check{tail}"
    if total:
        what = f"{units} of {total} instances" + (", evenly spread" if units < total else "")
    else:
        what = "as a whole (not made of the scene's instances)"
    if outcome.dofs_checked < outcome.dofs_total:
        what += (f", {outcome.dofs_checked} of {outcome.dofs_total} degrees of freedom"
                 + (" each" if total else ""))
    return f"{f.xml_name}: {what}: {', '.join(done)}{tail}"
