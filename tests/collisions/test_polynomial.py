"""Root finding and positive intervals of the continuous-time polynomials."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fosssim.collisions.polynomial import (evaluate, first_time, positive_intervals,
                                           real_roots)


def from_roots(roots: list[float], lead: float = 1.0) -> list[float]:
    return list(lead * np.poly(roots)) if roots else [lead]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=1, max_size=5, unique=True),
       st.floats(0.01, 100) | st.floats(-100, -0.01))
def test_real_roots_of_products_of_linear_factors(roots: list[float], lead: float) -> None:
    roots = sorted(roots)
    if min(np.diff(roots), default=1.0) < 1e-3:
        return  # clustered roots are ill-conditioned; separate tests cover double roots
    found = real_roots(from_roots(roots, lead))
    assert len(found) == len(roots)
    assert np.allclose(found, roots, atol=1e-9)


# Coefficients 0 or of size >= 1e-3: the sign is probed at root -/+ 1, which cannot tell
# anything for roots beyond 2^53 (a leading coefficient of 1e-266 puts one there).
COEFF = st.just(0.0) | st.floats(1e-3, 10) | st.floats(-10, -1e-3)


@settings(max_examples=200, deadline=None)
@given(st.lists(COEFF, min_size=1, max_size=6))
def test_positive_intervals_agree_with_the_sign(coeffs: list[float]) -> None:
    iv = positive_intervals(coeffs)
    roots = real_roots(coeffs)
    for t in np.linspace(-5, 5, 101):
        if any(abs(t - r) < 1e-6 for r in roots):
            continue
        inside = any(s < t < e for s, e in iv)
        assert inside == (evaluate(coeffs, t) > 0), (coeffs, t, iv)


def test_leading_zeros_lower_the_degree() -> None:
    assert real_roots([0.0, 0.0, 2.0, -1.0]) == [0.5]
    assert positive_intervals([0.0, 0.0, -1.0, 1.0]) == [(-math.inf, 1.0)]
    assert positive_intervals([0.0, 0.0, 0.0]) == []
    assert positive_intervals([0.0, 3.0]) == [(-math.inf, math.inf)]
    assert positive_intervals([]) == []
    # degree 5 with three zero leading coefficients: a quadratic
    assert np.allclose(real_roots([0.0, 0.0, 0.0, 1.0, 0.0, -4.0]), [-2.0, 2.0])


def test_roots_at_zero_and_complex_pairs() -> None:
    assert real_roots([1.0, 0.0, 0.0]) == [0.0, 0.0]
    assert real_roots([1.0, 0.0, 1.0]) == []  # t^2 + 1
    assert np.allclose(real_roots([1.0, 0.0, 0.0, 0.0, 0.0, -1.0]), [1.0])  # t^5 - 1
    # a complex pair closer than 1e-8 to the axis counts as a double root
    assert len(real_roots([1.0, -2.0, 1.0 + 1e-18])) == 2


def test_first_time_of_approaching_discs() -> None:
    # centres 3 apart closing at 4 per step, radii summing to 1: contact at t = 0.5
    d, u, r = 3.0, -4.0, 1.0
    overlap = [-u * u, -2 * u * d, r * r - d * d]
    approach = [-u * u, -u * d]
    assert abs(first_time([overlap, approach]) - 0.5) < 1e-15
    # moving apart: overlapping at the start but never approaching
    assert first_time([[-16.0, -2 * 4.0 * 0.5, 1.0 - 0.25], [-16.0, -4.0 * 0.5]]) == math.inf
    assert first_time([]) == math.inf


def test_touching_intervals_meet_in_a_point() -> None:
    # t > 0.5 and t < 0.5 as closed intervals meet at 0.5
    assert first_time([[1.0, -0.5], [-1.0, 0.5]]) == 0.5
    assert first_time([[1.0, -2.0]]) == math.inf  # positive only after t = 2
