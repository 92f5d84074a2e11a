"""elasticbodybendingforce: W = alpha (theta - theta0)^2 / (2 (|e1_rest| + |e2_rest|))."""

import numpy as np
import pytest

from forcecheck import (assert_derivatives, gradient, only_force, rigidly_moved, system_with)
from fosssim.scene import ForceSpec

def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


HINGE = np.array([[0.0, -0.6], [0.1, 0.0], [0.0, 0.6]])


def hinge(theta0: float = 0.0, alpha: float = 1.5) -> list[ForceSpec]:
    return [ForceSpec(type="elasticbodybendingforce", i1=0, i2=1, i3=2, alpha=alpha,
                      theta0=theta0)]


@pytest.mark.parametrize("theta0", [0.0, 1.2, -2.7])
def test_derivatives_match_finite_differences(theta0: float) -> None:
    s = system_with(HINGE, hinge(theta0))
    rng = np.random.default_rng(2)
    assert_derivatives(only_force(s), s.x0 + 0.05 * rng.standard_normal(6))


def test_straight_hinge_is_legal_and_exact() -> None:
    # theta = 0: the gradient vanishes, the Hessian is c dtheta dtheta^T (rank 1).
    straight = np.array([[0.0, 0.0], [0.5, 0.0], [1.2, 0.0]])
    s = system_with(straight, hinge(0.0))
    f = only_force(s)
    np.testing.assert_allclose(gradient(f, s.x0, s.v0), 0.0, atol=1e-14)
    assert_derivatives(f, s.x0)
    # and bent away from a straight rest angle
    assert_derivatives(system_with(straight, hinge(0.8)).forces[0], s.x0)


def test_folded_hinge_away_from_the_branch_cut() -> None:
    # x1 == x3 in the scene (course test02): theta = pi, a legal rest shape for its edges
    folded = np.array([[0.0, 0.0], [0.6, 0.0], [0.0, 0.0]])
    s = system_with(folded, hinge(0.0, alpha=0.01))
    x = s.x0 + np.array([0, 0.01, 0, 0, 0, -0.01])  # move off theta = pi (atan2's jump)
    assert_derivatives(only_force(s), x)


def test_rest_lengths_come_from_the_scene_not_the_state() -> None:
    s = system_with(HINGE, hinge(0.0, alpha=2.0))
    f = only_force(s)
    rest = np.linalg.norm(HINGE[1] - HINGE[0]) + np.linalg.norm(HINGE[2] - HINGE[1])
    theta = np.arctan2(cross(HINGE[1] - HINGE[0], HINGE[2] - HINGE[1]),
                       np.dot(HINGE[1] - HINGE[0], HINGE[2] - HINGE[1]))
    # Scaling the state about the hinge leaves theta and so W unchanged.
    x = (2.0 * (HINGE - HINGE[1]) + HINGE[1]).ravel()
    assert f.energy(x, s.v0) == pytest.approx(2.0 * theta**2 / (2 * rest), rel=1e-12)


def test_rigid_motion_gives_no_force() -> None:
    e1, e2 = HINGE[1] - HINGE[0], HINGE[2] - HINGE[1]
    theta = float(np.arctan2(cross(e1, e2), np.dot(e1, e2)))
    s = system_with(HINGE, hinge(theta))
    x = rigidly_moved(s.x0, -1.1, (0.3, 4.0))
    np.testing.assert_allclose(gradient(only_force(s), x, s.v0), 0.0, atol=1e-12)


def test_force_has_no_net_force_or_torque() -> None:
    s = system_with(HINGE, hinge(0.4))
    g = gradient(only_force(s), s.x0, s.v0).reshape(3, 2)
    np.testing.assert_allclose(g.sum(axis=0), 0.0, atol=1e-13)
    assert abs(np.sum(cross(HINGE, g))) < 1e-13
