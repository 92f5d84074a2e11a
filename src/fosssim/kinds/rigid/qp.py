"""A strictly convex quadratic program with inequality constraints, by Goldfarb-Idnani.

    minimise ½ xᵀ G x + g0ᵀ x   subject to   CIᵀ x + ci0 >= 0

(G (n, n) symmetric positive definite, g0 (n,), CI (n, m), ci0 (m,)). The dual
active-set method of Goldfarb and Idnani (1983): start from the unconstrained
minimum, add the most violated constraint, take full or partial steps that drop
constraints whose multipliers would turn negative, keep G = L Lᵀ factored as
J = L⁻ᵀ with a growing triangular R (Givens rotations on both).

Why not the PyPI package ``quadprog`` (the same method): the course's program
uses a solver that stops early, at the top of every iteration, when the total
violation sum_k |min(0, s_k)| is at most m · eps · trace(G) · trace(J) · 100
(eps = 2.2e-16), so that approach speeds below that are left as they are. That
rule decides which contacts a velocity projection leaves untouched, and with
them the results of gr-velocity-projection (and whether it ends at all);
``quadprog`` has no such rule and cannot be given one. So the method is written
here, with that rule and the same choice of constraint (the most violated, the
first of equals), step lengths and degeneracy test.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["solve_qp", "QpFailed", "violation_tolerance"]

FloatArray = NDArray[np.float64]
_EPS = float(np.finfo(np.float64).eps)


class QpFailed(RuntimeError):
    """The constraints cannot all be met, or the method did not end in its bound of steps."""


def _forward(L: FloatArray, b: FloatArray) -> FloatArray:
    """y with L y = b, L (n, n) lower triangular: row by row, as the original eliminates.
    (Written out: LAPACK's call overhead is far above the work at these sizes.)"""
    y = np.zeros(b.shape[0])
    for i in range(b.shape[0]):
        y[i] = (b[i] - float(L[i, :i] @ y[:i])) / L[i, i]
    return y


def _backward(L: FloatArray, y: FloatArray) -> FloatArray:
    """x with Lᵀ x = y, L (n, n) lower triangular."""
    n = y.shape[0]
    x = np.zeros(n)
    for i in range(n - 1, -1, -1):
        x[i] = (y[i] - float(L[i + 1:, i] @ x[i + 1:])) / L[i, i]
    return x


def _inverse_transpose(L: FloatArray) -> FloatArray:
    """J = L⁻ᵀ: row i of J is L⁻¹ e_i."""
    n = L.shape[0]
    return np.array([_forward(L, np.eye(n)[i]) for i in range(n)])


def violation_tolerance(G: FloatArray, m: int) -> float:
    """The early-exit bound m · eps · trace(G) · trace(L⁻ᵀ) · 100 (G = L Lᵀ)."""
    J = _inverse_transpose(np.linalg.cholesky(G))
    return m * _EPS * float(np.trace(G)) * float(np.trace(J)) * 100.0


def solve_qp(G: FloatArray, g0: FloatArray, CI: FloatArray, ci0: FloatArray,
             max_iterations: int | None = None) -> FloatArray:
    """The minimiser x (n,); QpFailed when there is none or the method does not end."""
    n = int(g0.shape[0])
    m = int(CI.shape[1]) if CI.ndim == 2 else 0
    c1 = float(np.trace(G))
    L = np.linalg.cholesky(G)
    J = _inverse_transpose(L)
    c2 = float(np.trace(J))
    x = -_backward(L, _forward(L, g0))
    if m == 0:
        return x
    tol = m * _EPS * c1 * c2 * 100.0
    R = np.zeros((n, n))
    r_norm = [1.0]
    A = np.zeros(m + n + 1, dtype=np.int64)   # the active constraints, in order
    u = np.zeros(m + n + 1)                   # their multipliers
    iq = 0
    iai = np.arange(m)                        # -1: active
    iaexcl = np.ones(m, dtype=bool)           # False: linearly dependent this round
    limit = max_iterations if max_iterations is not None else 20 * (m + n) + 100

    def delete_constraint(l_: int) -> None:
        nonlocal iq
        qq = next(i for i in range(iq) if A[i] == l_)
        for i in range(qq, iq - 1):
            A[i] = A[i + 1]
            u[i] = u[i + 1]
            R[:, i] = R[:, i + 1]
        A[iq - 1] = A[iq]
        u[iq - 1] = u[iq]
        A[iq] = 0
        u[iq] = 0.0
        R[:iq, iq - 1] = 0.0
        iq -= 1
        for j in range(qq, iq):
            cc, ss = R[j, j], R[j + 1, j]
            h = math.hypot(cc, ss)
            if abs(h) < _EPS:
                continue
            cc, ss = cc / h, ss / h
            R[j + 1, j] = 0.0
            if cc < 0.0:
                R[j, j] = -h
                cc, ss = -cc, -ss
            else:
                R[j, j] = h
            xny = ss / (1.0 + cc)
            for k in range(j + 1, iq):
                t1, t2 = R[j, k], R[j + 1, k]
                R[j, k] = t1 * cc + t2 * ss
                R[j + 1, k] = xny * (t1 + R[j, k]) - t2
            t1, t2 = J[:, j].copy(), J[:, j + 1].copy()
            J[:, j] = t1 * cc + t2 * ss
            J[:, j + 1] = xny * (J[:, j] + t1) - t2

    def add_constraint(d: FloatArray) -> bool:
        nonlocal iq
        for j in range(n - 1, iq, -1):
            cc, ss = d[j - 1], d[j]
            h = math.hypot(cc, ss)
            if abs(h) < _EPS:
                continue
            d[j] = 0.0
            ss, cc = ss / h, cc / h
            if cc < 0.0:
                cc, ss = -cc, -ss
                d[j - 1] = -h
            else:
                d[j - 1] = h
            xny = ss / (1.0 + cc)
            t1, t2 = J[:, j - 1].copy(), J[:, j].copy()
            J[:, j - 1] = t1 * cc + t2 * ss
            J[:, j] = xny * (J[:, j - 1] + t1) - t2
        iq += 1
        R[:iq, iq - 1] = d[:iq]
        if abs(d[iq - 1]) <= _EPS * r_norm[0]:
            return False   # the constraint depends on the active ones
        r_norm[0] = max(r_norm[0], abs(d[iq - 1]))
        return True

    iterations = 0
    while True:                                            # step 1
        iterations += 1
        if iterations > limit:
            raise QpFailed(f"the projection did not end in {limit} steps ({m} constraints)")
        for i in range(iq):
            iai[A[i]] = -1
        s = CI.T @ x + ci0
        iaexcl[:] = True
        psi = float(np.minimum(s, 0.0).sum())
        if abs(psi) <= tol:
            return x   # what is left is round-off: the original stops here
        u_old, a_old, x_old = u[:iq].copy(), A[:iq].copy(), x.copy()
        ss_min, ip = 0.0, 0
        added = False
        while not added:                                   # step 2: the most violated
            for i in range(m):
                if s[i] < ss_min and iai[i] != -1 and iaexcl[i]:
                    ss_min, ip = float(s[i]), i
            if ss_min >= 0.0:
                return x
            normal = CI[:, ip]
            u[iq] = 0.0
            A[iq] = ip
            while True:                                    # step 2a: directions
                iterations += 1
                if iterations > limit:
                    raise QpFailed(f"the projection did not end in {limit} steps "
                                   f"({m} constraints)")
                d = J.T @ normal
                z = J[:, iq:] @ d[iq:]
                r = np.zeros(iq)
                for i in range(iq - 1, -1, -1):
                    acc = float(R[i, i + 1:iq] @ r[i + 1:iq])
                    r[i] = (d[i] - acc) / R[i, i]
                t1, drop = math.inf, -1                    # step 2b: step lengths
                for k in range(iq):
                    if r[k] > 0.0 and u[k] / r[k] < t1:
                        t1, drop = u[k] / r[k], int(A[k])
                t2 = -s[ip] / float(z @ normal) if abs(float(z @ z)) > _EPS else math.inf
                t = min(t1, t2)
                if t >= math.inf:
                    raise QpFailed("the constraints cannot all be met")
                if t2 >= math.inf:                         # a step in the dual space only
                    u[:iq] -= t * r
                    u[iq] += t
                    iai[drop] = drop
                    delete_constraint(drop)
                    continue
                x = x + t * z                              # primal and dual step
                u[:iq] -= t * r
                u[iq] += t
                if abs(t - t2) < _EPS:                     # full step: ip joins the active set
                    if not add_constraint(d):
                        iaexcl[ip] = False
                        delete_constraint(ip)
                        iai[:] = np.arange(m)
                        for i in range(min(iq, len(a_old))):
                            A[i] = a_old[i]
                            u[i] = u_old[i]
                            iai[A[i]] = -1
                        x = x_old.copy()
                        break                              # back to step 2
                    iai[ip] = -1
                    added = True
                    break
                iai[drop] = drop                           # partial step: drop one
                delete_constraint(drop)
                s[ip] = float(CI[:, ip] @ x + ci0[ip])
