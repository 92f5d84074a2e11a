"""The user-replaceable pieces of collision handling (Theme 2's exercises), by name.

Collision handling is not a force or an integrator, so a user's module replaces it piece by
piece, per contact, with ``@fosssim.register_collision_hook(NAME)`` (into the catalogue being
loaded, like forces). The handlers keep finding contacts themselves (broad phase, distance
tests, visiting order); a hook computes what one contact does. Names and signatures (all
vectors are numpy arrays of shape (2,), masses floats, ``inf`` for a fixed particle):

Impulses (``simple`` and ``continuous-time`` collisions):

- ``particle-particle-response(m1, m2, v1, v2, n, cor) -> (dv1, dv2)``
- ``particle-edge-response(m1, m2, m3, v1, v2, v3, alpha, n, cor) -> (dv1, dv2, dv3)``
  (particle 1 against the edge from 2 to 3, ``alpha`` the clamped closest-point parameter)
- ``particle-halfplane-response(m1, v1, n, cor) -> dv1``

  ``n`` is the unit normal from the particle to the other body, ``v`` the velocities the
  impulse is computed from, ``cor`` the coefficient of restitution; the result is the
  change of each velocity. A fixed particle's change is ignored.

Penalty force (``penalty`` and ``hybrid``), called for every pair closer than the sum of
its radii plus the thickness ``h``:

- ``penalty-particle-particle(x1, x2, r1, r2, k, h) -> grad (2, 2)``
- ``penalty-particle-edge(x1, x2, x3, r1, r_edge, k, h) -> grad (3, 2)``
- ``penalty-particle-halfplane(x1, p, nh, r1, k, h) -> grad (1, 2) or (2,)``
  (``p`` a point of the halfplane, ``nh`` its normal, not necessarily unit)

  returning dU/dx of the pair's particles (the force is its negative).

Continuous-time detection (``continuous-time`` and ``hybrid``): over a step each particle
moves from ``x`` to ``x + dx``; a hook returns polynomials in t (coefficient lists, highest
degree first) that are all positive where the pair overlaps and approaches; the first such
t in [0, 1] is the contact:

- ``ccd-particle-particle(x1, x2, dx1, dx2, r) -> [overlap, approach]`` (r = r1 + r2)
- ``ccd-particle-edge(x1, x2, x3, dx1, dx2, dx3, r) -> [polynomials]`` (r = r1 + r_edge)
- ``ccd-particle-halfplane(x1, dx1, p, nh, r) -> [polynomials]``

Without hooks the handlers call the built-in functions directly (:data:`BUILTIN`), so the
built-in path is the same code as before hooks existed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from fosssim.system import System

__all__ = ["HOOK_NAMES", "Hooks", "hooks_for", "check_hook_name"]

FloatArray = NDArray[np.float64]

RESPONSES = ("particle-particle-response", "particle-edge-response",
             "particle-halfplane-response")
PENALTY = ("penalty-particle-particle", "penalty-particle-edge", "penalty-particle-halfplane")
CCD = ("ccd-particle-particle", "ccd-particle-edge", "ccd-particle-halfplane")
HOOK_NAMES = RESPONSES + PENALTY + CCD


def check_hook_name(name: str) -> None:
    if name not in HOOK_NAMES:
        raise ValueError(f"unknown collision hook {name!r}; expected one of "
                         + ", ".join(HOOK_NAMES))


def _line(fn: Any) -> int | None:
    code = getattr(fn, "__code__", None)
    return code.co_firstlineno if code is not None else None


def _error(name: str, fn: Any, what: str) -> Exception:
    from fosssim.usercode import UserCodeError
    return UserCodeError(f"collision hook '{name}' ({getattr(fn, '__name__', 'function')}) "
                         f"{what}", _line(fn))


def _rows(name: str, fn: Any, result: Any, rows: int) -> FloatArray:
    """``result`` as a finite (rows, 2) float array, or a UserCodeError saying what it is."""
    try:
        a = np.asarray(result, dtype=np.float64)
    except (TypeError, ValueError):
        raise _error(name, fn, f"returned {type(result).__name__}; expected {rows} "
                     "vector(s) of 2 numbers") from None
    if a.size != 2 * rows:
        raise _error(name, fn, f"returned an array of shape {a.shape}; expected "
                     + ("(2,)" if rows == 1 else f"{rows} vectors of 2 numbers ({rows}, 2)"))
    a = a.reshape(rows, 2)
    if not np.isfinite(a).all():
        raise _error(name, fn, f"returned {a.tolist()}: a NaN or infinite entry")
    return a


class _Responses:
    """User impulse hooks under the built-ins' vectorized signatures (K contacts)."""

    def __init__(self, user: Mapping[str, Callable[..., Any]], cor: float):
        from fosssim.collisions import response
        self.cor = cor
        self.pp_fn = user.get("particle-particle-response")
        self.pe_fn = user.get("particle-edge-response")
        self.ph_fn = user.get("particle-halfplane-response")
        if self.pp_fn is None:
            self.particle_particle = response.particle_particle  # type: ignore[method-assign]
        if self.pe_fn is None:
            self.particle_edge = response.particle_edge  # type: ignore[method-assign]
        if self.ph_fn is None:
            self.particle_halfplane = response.particle_halfplane  # type: ignore[method-assign]

    @staticmethod
    def _keep(d: FloatArray, M: FloatArray) -> FloatArray:
        d[np.isinf(M)] = 0.0  # a fixed particle's velocity never changes
        return d

    def particle_particle(self, M1: FloatArray, M2: FloatArray, u1: FloatArray, u2: FloatArray,
                          nhat: FloatArray, cfactor: float) -> tuple[FloatArray, FloatArray]:
        name, fn = "particle-particle-response", self.pp_fn
        out = [_rows(name, fn, fn(float(M1[k]), float(M2[k]), u1[k].copy(), u2[k].copy(),
                                  nhat[k].copy(), self.cor), 2) for k in range(len(M1))]
        d = np.array(out).reshape(-1, 2, 2)
        return self._keep(d[:, 0], M1), self._keep(d[:, 1], M2)

    def particle_edge(self, M1: FloatArray, M2: FloatArray, M3: FloatArray, u1: FloatArray,
                      u2: FloatArray, u3: FloatArray, alpha: FloatArray, nhat: FloatArray,
                      cfactor: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        name, fn = "particle-edge-response", self.pe_fn
        out = [_rows(name, fn, fn(float(M1[k]), float(M2[k]), float(M3[k]), u1[k].copy(),
                                  u2[k].copy(), u3[k].copy(), float(alpha[k]), nhat[k].copy(),
                                  self.cor), 3) for k in range(len(M1))]
        d = np.array(out).reshape(-1, 3, 2)
        return self._keep(d[:, 0], M1), self._keep(d[:, 1], M2), self._keep(d[:, 2], M3)

    def particle_halfplane(self, M1: FloatArray, u1: FloatArray, nhat: FloatArray,
                           cfactor: float) -> FloatArray:
        name, fn = "particle-halfplane-response", self.ph_fn
        out = [_rows(name, fn, fn(float(M1[k]), u1[k].copy(), nhat[k].copy(), self.cor), 1)
               for k in range(len(M1))]
        return self._keep(np.array(out).reshape(-1, 2), M1)


def _polynomials(name: str, fn: Callable[..., Any]) -> Callable[..., list[list[float]]]:
    """A user's ccd hook, its result checked: a list of coefficient lists of finite floats."""
    def call(*args: Any) -> list[list[float]]:
        vecs = [np.array(a, dtype=np.float64) if isinstance(a, tuple) else float(a)
                for a in args]
        result = fn(*vecs)
        try:
            polys = [[float(c) for c in np.atleast_1d(np.asarray(p, dtype=np.float64))]
                     for p in result]
        except (TypeError, ValueError):
            raise _error(name, fn, f"returned {type(result).__name__}; expected a list of "
                         "polynomials, each a list of coefficients (highest degree first)") from None
        if not polys or any(not p for p in polys):
            raise _error(name, fn, "returned no polynomial, or an empty one; expected a "
                         "list of coefficient lists")
        if not all(np.isfinite(c) for p in polys for c in p):
            raise _error(name, fn, f"returned a NaN or infinite coefficient: {polys}")
        return polys
    return call


class Hooks:
    """What a System's collision handling calls for one contact: built-in or the user's."""

    def __init__(self, user: Mapping[str, Callable[..., Any]], cor: float):
        from fosssim.collisions import ccd
        self.user = dict(user)
        self.responses: Any = _Responses(user, cor) if any(n in user for n in RESPONSES) \
            else _builtin_responses()
        self.pp_polynomials = _polynomials("ccd-particle-particle", user["ccd-particle-particle"]) \
            if "ccd-particle-particle" in user else ccd.pp_polynomials
        self.pe_polynomials = _polynomials("ccd-particle-edge", user["ccd-particle-edge"]) \
            if "ccd-particle-edge" in user else ccd.pe_polynomials
        self.ph_polynomials = _polynomials("ccd-particle-halfplane", user["ccd-particle-halfplane"]) \
            if "ccd-particle-halfplane" in user else ccd.ph_polynomials
        self.penalty = {n: user[n] for n in PENALTY if n in user}

    def add_penalty_gradient(self, shapes: Any, contacts: Any, X: FloatArray, k: float,
                             h: float, grad: FloatArray, rows: FloatArray) -> None:
        """+grad U of the penalty force into ``grad`` (2N,), contact by contact in visiting
        order: the user's hook for its kinds, the built-in's ``rows`` ((K, 2): +grad U on
        the obstacle's side of each contact) for the others. ``X``: positions (N, 2)."""
        from fosssim.impulse import PE, PP
        G = grad.reshape(-1, 2)
        for c in range(len(contacts)):
            kind, i, o = int(contacts.kind[c]), int(contacts.i[c]), int(contacts.other[c])
            r1 = float(shapes.radii[i])
            if kind == PP:
                name = "penalty-particle-particle"
                who = [i, o]
                fn = self.penalty.get(name)
                if fn is not None:
                    g = _rows(name, fn, fn(X[i].copy(), X[o].copy(), r1,
                                           float(shapes.radii[o]), k, h), 2)
                else:
                    g = np.array([-rows[c], rows[c]])
            elif kind == PE:
                name = "penalty-particle-edge"
                a, b = (int(e) for e in shapes.edges[o])
                who = [i, a, b]
                fn = self.penalty.get(name)
                if fn is not None:
                    g = _rows(name, fn, fn(X[i].copy(), X[a].copy(), X[b].copy(), r1,
                                           float(shapes.edge_radii[o]), k, h), 3)
                else:
                    al = float(contacts.alpha[c])
                    g = np.array([-rows[c], (1.0 - al) * rows[c], al * rows[c]])
            else:
                name = "penalty-particle-halfplane"
                who = [i]
                fn = self.penalty.get(name)
                if fn is not None:
                    g = _rows(name, fn, fn(X[i].copy(), shapes.hp_points[o].copy(),
                                           shapes.hp_normals[o].copy(), r1, k, h), 1)
                else:
                    g = np.array([-rows[c]])
            for row, p in zip(g, who):
                G[p] += row


def _builtin_responses() -> Any:
    from fosssim.collisions import response
    return response


def hooks_for(system: System) -> Hooks | None:
    """The hooks of ``system``'s catalogue, or None when it has none (the built-in path)."""
    user = getattr(system.catalogue, "collision_hooks", None)
    if not user:
        return None
    c = system.scene.collision if system.scene is not None else None
    return Hooks(user, float(c.COR) if c is not None else 1.0)
