"""Contact responses: new velocities for the bodies given the step's contacts.

Each response is a pure function ``(N, mass3, free3, qdot) -> qdot'`` over flat
arrays: N (3n, K) the contact matrix, mass3 (3n,) the diagonal of the mass
matrix (M, M, I per body), free3 (3n,) which rows belong to free bodies, qdot
(3n,) the velocities after the integrator (V.x, V.y, omega per body). Fixed
bodies keep their velocities; contacts between two fixed bodies are left out
(nothing can change their speeds).

- ``lcp``: inelastic impulses, lambda from the LCP w = A lambda + b with
  A = Nᵀ M⁻¹ N, b = Nᵀ q̇ (M⁻¹ zero for fixed bodies); q̇ += M⁻¹ N lambda.
- ``velocity-projection``: the nearest velocity in the kinetic metric with
  Nᵀ v >= 0, a QP over the free bodies; it keeps approach speeds below its
  early-exit tolerance (see ``qp``), where lcp zeroes them.
- ``gr-lcp``, ``gr-velocity-projection`` (generalized reflections, elastic):
  repeat { S = contacts with Nᵀ q̇ < -1e-14; stop if none; q̇* = the inelastic
  response with S only; q̇ = q̇ + 2 (q̇* - q̇) }, S recomputed every pass. The
  original can loop forever (an approach speed between -1e-14 and the solver's
  tolerance is reflected into itself): here at most ``MAX_GR_PASSES`` passes are
  made, then :class:`ContactResponseError` says which contacts still approach.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.rigid.lcp import LcpFailed, solve_lcp
from fosssim.kinds.rigid.qp import QpFailed, solve_qp, violation_tolerance

__all__ = ["lcp_response", "velocity_projection", "generalized_reflection", "respond",
           "ContactResponseError", "APPROACHING", "MAX_GR_PASSES", "RESPONSE_FUNCTIONS"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
Response = Callable[[FloatArray, FloatArray, BoolArray, FloatArray], FloatArray]

APPROACHING = -1e-14
"""A contact whose normal speed (m/s) is below this is approaching (generalized reflections)."""
MAX_GR_PASSES = 1000
"""Passes of a generalized reflection before it is given up with an error."""


class ContactResponseError(RuntimeError):
    """A contact response that cannot be computed (or, for a generalized reflection, does
    not end); the message says what and which contacts."""


def lcp_response(N: FloatArray, mass3: FloatArray, free3: BoolArray,
                 qdot: FloatArray) -> FloatArray:
    """Inelastic impulses by the LCP (Dantzig pivoting, contacts in their order)."""
    if N.shape[1] == 0:
        return qdot.copy()
    minv = np.where(free3, 1.0 / mass3, 0.0)
    A = N.T @ (minv[:, None] * N)
    b = N.T @ qdot
    try:
        lam = solve_lcp(A, b)
    except LcpFailed as exc:
        raise ContactResponseError(f"lcp: {exc}") from None
    return qdot + minv * (N @ lam)


def velocity_projection(N: FloatArray, mass3: FloatArray, free3: BoolArray,
                        qdot: FloatArray) -> FloatArray:
    """The velocity of the free bodies nearest to ``qdot`` in the kinetic metric with
    Nᵀ v >= 0: min ½ vᵀ M v - vᵀ M q̇ (Goldfarb-Idnani, the original's early exit)."""
    if N.shape[1] == 0 or not free3.any():
        return qdot.copy()
    G = np.diag(mass3[free3])
    g0 = -(mass3[free3] * qdot[free3])
    CI = N[free3, :]
    ci0 = N[~free3, :].T @ qdot[~free3]   # the fixed bodies' part of each normal speed
    try:
        v = solve_qp(G, g0, CI, ci0)
    except QpFailed as exc:
        raise ContactResponseError(f"velocity-projection: {exc}") from None
    out = qdot.copy()
    out[free3] = v
    return out


def generalized_reflection(inelastic: Response, name: str, N: FloatArray, mass3: FloatArray,
                           free3: BoolArray, qdot: FloatArray,
                           max_passes: int = MAX_GR_PASSES) -> FloatArray:
    """Elastic response by repeated reflection about the inelastic one (``inelastic``)."""
    q = qdot.copy()
    for _ in range(max_passes):
        g = N.T @ q
        S = np.flatnonzero(g < APPROACHING)
        if S.size == 0:
            return q
        star = inelastic(N[:, S], mass3, free3, q)
        q = q + 2.0 * (star - q)
    g = N.T @ q
    S = np.flatnonzero(g < APPROACHING)
    if S.size == 0:
        return q
    worst = int(S[np.argmin(g[S])])
    hint = ""
    if name == "gr-velocity-projection":
        tol = violation_tolerance(np.diag(mass3[free3]), len(S)) if free3.any() else 0.0
        hint = (f"; approach speeds between {APPROACHING:g} and the projection's tolerance "
                f"({tol:.3g}) are reflected into themselves: gr-lcp zeroes them")
    raise ContactResponseError(
        f"{name}: contacts still approach after {max_passes} passes ({S.size} of {len(g)}; "
        f"contact {worst} at {g[worst]:.3g} m/s){hint}")


RESPONSE_FUNCTIONS: dict[str, Response] = {
    "lcp": lcp_response,
    "velocity-projection": velocity_projection,
}


def respond(response: str, N: FloatArray, mass3: FloatArray, free3: BoolArray,
            qdot: FloatArray, max_passes: int = MAX_GR_PASSES) -> FloatArray:
    """The response named ``response`` (the scene's) applied to ``qdot``."""
    if response.startswith("gr-"):
        inelastic = RESPONSE_FUNCTIONS[response[3:]]
        return generalized_reflection(inelastic, response, N, mass3, free3, qdot, max_passes)
    return RESPONSE_FUNCTIONS[response](N, mass3, free3, qdot)
