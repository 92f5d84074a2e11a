"""Where polynomials are positive, and the first time several are positive together.

Continuous-time detection writes "overlapping" and "approaching" as
polynomial inequalities p(t) > 0 in the step's time t (spec, "Continuous-time").
This module finds the intervals where a polynomial of degree up to 5 (or more)
is positive and the first t >= 0 in all of them, with the original's rules:

- coefficients run from the highest degree down (c0 t^n + ... + cn);
- real roots: closed forms up to degree 2, above that the eigenvalues of the
  companion matrix whose imaginary part is below 1e-8, polished by Newton steps; the sign between and beyond roots is taken by
  evaluating the polynomial (Horner) at midpoints and at root -/+ 1;
- leading coefficients that are exactly zero lower the degree (a static edge
  makes every particle-edge polynomial lose its top terms);
- intervals are closed when intersected and merged: touching intervals meet
  in a single point, which counts as a time of contact.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["evaluate", "real_roots", "positive_intervals", "intersect", "first_time",
           "Interval"]

FloatArray = NDArray[np.float64]
Interval = tuple[float, float]

_IMAG_TOL = 1e-8
_INF = math.inf


def evaluate(c: Sequence[float], t: float) -> float:
    """p(t) by Horner's rule, highest coefficient first."""
    r = 0.0
    for ck in c:
        r = r * t + ck
    return r


def _derivative(c: Sequence[float]) -> list[float]:
    n = len(c) - 1
    return [float(ck) * (n - k) for k, ck in enumerate(c[:-1])]


def _polish(c: Sequence[float], r: float) -> float:
    """A few Newton steps from the eigenvalue root, kept only while |p| shrinks."""
    dc = _derivative(c)
    p = evaluate(c, r)
    for _ in range(3):
        d = evaluate(dc, r)
        if p == 0.0 or d == 0.0 or not math.isfinite(d):
            break
        r2 = r - p / d
        p2 = evaluate(c, r2)
        if not abs(p2) < abs(p):
            break
        r, p = r2, p2
    return r


def real_roots(c: Sequence[float]) -> list[float]:
    """The real roots of a polynomial (highest coefficient first), sorted.

    Exactly-zero leading coefficients are dropped; a constant has no roots.
    """
    k = 0
    while k < len(c) and c[k] == 0.0:
        k += 1
    c = list(c[k:])
    if len(c) < 2:
        return []
    if len(c) == 2:
        return [-c[1] / c[0]]
    if len(c) == 3:
        return _quadratic_roots(c[0], c[1], c[2])
    z = _companion_roots(c)
    real = [float(r.real) for r in z if abs(r.imag) < _IMAG_TOL]
    return sorted(_polish(c, r) for r in real)


def _quadratic_roots(a: float, b: float, c: float) -> list[float]:
    """Real roots of a t^2 + b t + c (a != 0), in the cancellation-free form.

    A complex pair whose imaginary part is below the tolerance counts as a
    double real root, as for higher degrees.
    """
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        if math.sqrt(-disc) / (2.0 * abs(a)) < _IMAG_TOL:
            return [-b / (2.0 * a)] * 2
        return []
    q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
    if q == 0.0:  # b = c = 0
        return [0.0, 0.0]
    return sorted((q / a, c / q))


def _companion_roots(c: list[float]) -> NDArray[np.complex128]:
    """All roots as the eigenvalues of the companion matrix (c[0] != 0)."""
    n = len(c) - 1
    C = np.zeros((n, n))
    C[0, :] = -np.asarray(c[1:], dtype=np.float64) / c[0]
    C[np.arange(1, n), np.arange(n - 1)] = 1.0
    return np.linalg.eigvals(C)


def _consolidate(intervals: list[Interval]) -> list[Interval]:
    """Sorted, with overlapping or touching intervals merged."""
    out: list[Interval] = []
    for s, e in sorted(intervals):
        if out and s <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], e))
        else:
            out.append((s, e))
    return out


def positive_intervals(c: Sequence[float]) -> list[Interval]:
    """Intervals (bounded by roots or infinity) on which p > 0, sorted and merged."""
    if len(c) == 0:
        return []
    if len(c) == 1:
        return [(-_INF, _INF)] if c[0] > 0 else []
    roots = real_roots(c)
    if not roots:
        return [(-_INF, _INF)] if evaluate(c, 0.0) > 0 else []
    out: list[Interval] = []
    last = len(roots) - 1
    for k, r in enumerate(roots):
        if k == 0 and evaluate(c, r - 1.0) > 0:
            out.append((-_INF, r))
        if k == last and evaluate(c, r + 1.0) > 0:
            out.append((r, _INF))
        if k < last and evaluate(c, 0.5 * (r + roots[k + 1])) > 0:
            out.append((r, roots[k + 1]))
    return _consolidate(out)


def intersect(a: list[Interval], b: list[Interval]) -> list[Interval]:
    """Pairwise intersections of closed intervals, merged."""
    out = [(max(s1, s2), min(e1, e2)) for s1, e1 in a for s2, e2 in b
           if s2 <= e1 and s1 <= e2]
    return _consolidate(out)


def _next_time(intervals: list[Interval], t: float) -> float:
    for s, e in intervals:
        if e <= t:
            continue
        return t if s <= t else s
    return _INF


def first_time(polys: Sequence[Sequence[float]], t_max: float = 1.0) -> float:
    """First t >= 0 where every polynomial is >= 0 and > 0 just after; inf if none.

    Returns inf early when one polynomial alone has no such time up to
    ``t_max``: the intersection could not have one either.
    """
    inter: list[Interval] | None = None
    for c in polys:
        iv = positive_intervals(c)
        if _next_time([(s, e) for s, e in iv if s <= t_max], 0.0) > t_max:
            return _INF
        inter = iv if inter is None else intersect(inter, iv)
    if inter is None:
        return _INF
    return _next_time(inter, 0.0)
