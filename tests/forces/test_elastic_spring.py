"""elasticbodyspringforce: W = alpha/(2 l0) (l - l0)^2."""

import numpy as np
import pytest

from forcecheck import assert_derivatives, gradient, only_force, rigidly_moved, system_with
from fosssim.scene import ForceSpec

POINTS = np.array([[0.1, -0.3], [1.2, 0.4], [-0.5, 0.9]])


def springs(*pairs: tuple[int, int, float, float]) -> list[ForceSpec]:
    return [ForceSpec(type="elasticbodyspringforce", i1=i, i2=j, alpha=a, l0=l0)
            for i, j, a, l0 in pairs]


@pytest.mark.parametrize("l0", [0.4, 1.3, 3.0])  # compressed, near rest, stretched
def test_derivatives_match_finite_differences(l0: float) -> None:
    s = system_with(POINTS, springs((0, 1, 2.0, l0), (1, 2, 0.5, 0.7), (2, 0, 3.0, l0)))
    rng = np.random.default_rng(1)
    assert_derivatives(only_force(s), s.x0 + 0.1 * rng.standard_normal(6))


def test_energy_is_the_formula() -> None:
    s = system_with(POINTS[:2], springs((0, 1, 2.0, 0.5)))
    l = np.linalg.norm(POINTS[1] - POINTS[0])
    assert only_force(s).energy(s.x0, s.v0) == pytest.approx(2.0 / (2 * 0.5) * (l - 0.5) ** 2)


def test_rigid_motion_gives_no_force_at_rest_length() -> None:
    l = float(np.linalg.norm(POINTS[1] - POINTS[0]))
    s = system_with(POINTS[:2], springs((0, 1, 5.0, l)))
    x = rigidly_moved(s.x0, 0.7, (3.0, -2.0))
    np.testing.assert_allclose(gradient(only_force(s), x, s.v0), 0.0, atol=1e-12)


def test_force_is_along_the_spring_and_balanced() -> None:
    s = system_with(POINTS[:2], springs((0, 1, 2.0, 0.3)))
    g = gradient(only_force(s), s.x0, s.v0).reshape(2, 2)
    np.testing.assert_allclose(g[0] + g[1], 0.0, atol=1e-14)
    d = POINTS[1] - POINTS[0]
    assert abs(g[1, 0] * d[1] - g[1, 1] * d[0]) < 1e-14  # parallel to the spring
    assert np.dot(g[1], d) > 0  # stretched: the energy grows as i2 moves away
