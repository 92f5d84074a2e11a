"""The linear complementarity problem of contact impulses, by Dantzig's pivoting.

Find lambda (K,) with w = A lambda + b >= 0, lambda >= 0, wᵀ lambda = 0, for a
symmetric positive semi-definite A (K, K) (A = Nᵀ M⁻¹ N). The contacts are
taken in their order: each one whose w is negative is driven to w = 0 while
the contacts already settled keep w = 0 with lambda > 0 (the clamped set C) or
w > 0 with lambda = 0 (the rest, NC); a pivot moves an index between the two
when it would break its condition (the principal pivoting of Cottle and
Dantzig, in Baraff's "Fast contact force computation for nonpenetrating rigid
bodies" form). Every solution gives the same M⁻¹ N lambda, the velocity
change: the answer does not depend on which of several lambdas is found.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["solve_lcp", "LcpFailed"]

FloatArray = NDArray[np.float64]


class LcpFailed(RuntimeError):
    """The pivoting found no step (a problem without solution, or far too many pivots)."""


def solve_lcp(A: FloatArray, b: FloatArray, max_pivots: int | None = None) -> FloatArray:
    """lambda (K,) solving the LCP (A (K, K) symmetric PSD, b (K,))."""
    k = int(b.shape[0])
    lam = np.zeros(k)
    w = np.array(b, dtype=np.float64)
    if k == 0:
        return lam
    scale = max(float(np.max(np.abs(np.diag(A)))), 1e-300)
    # Directions this small relative to A are round-off of zero (a contact whose normal
    # depends on the clamped ones): no pivot is taken on them.
    tiny = 1e-13 * scale
    clamped: list[int] = []
    free_set: set[int] = set()
    budget = max_pivots if max_pivots is not None else 50 * k + 100
    for d in range(k):
        if w[d] >= 0:
            free_set.add(d)
            continue
        while True:
            budget -= 1
            if budget < 0:
                raise LcpFailed(f"the contact impulses were not found in {50 * k + 100} pivots "
                                f"({k} contacts)")
            dl = np.zeros(k)
            dl[d] = 1.0
            if clamped:
                c = np.array(clamped)
                sub = A[np.ix_(c, c)]
                try:
                    dl[c] = np.linalg.solve(sub, -A[c, d])
                except np.linalg.LinAlgError:
                    dl[c] = np.linalg.lstsq(sub, -A[c, d], rcond=None)[0]
            dw = A @ dl
            step, j = np.inf, -1
            if dw[d] > tiny:
                step, j = -w[d] / dw[d], d
            for i in clamped:
                if dl[i] < -1e-13:
                    s = -lam[i] / dl[i]
                    if s < step:
                        step, j = s, i
            for i in sorted(free_set):
                if dw[i] < -tiny:
                    s = -w[i] / dw[i]
                    if s < step:
                        step, j = s, i
            if j < 0:
                raise LcpFailed(f"contact {d}: no pivot brings its approach speed to 0 "
                                "(the problem has no solution)")
            step = max(step, 0.0)
            lam += step * dl
            w += step * dw
            if j == d:
                w[d] = 0.0
                clamped.append(d)
                break
            if j in free_set:
                free_set.discard(j)
                w[j] = 0.0
                clamped.append(j)
            else:
                clamped.remove(j)
                lam[j] = 0.0
                free_set.add(j)
    return lam
