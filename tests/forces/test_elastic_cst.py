"""elasticbodycstforce: the constant strain triangle, and the strain read-out for drawing."""

import numpy as np
import pytest

from forcecheck import (assert_derivatives, gradient, only_force, rigidly_moved, system_with)
from fosssim.forces.elastic_cst import triangle_strain
from fosssim.scene import ForceSpec

TRI = np.array([[0.0, 0.0], [1.0, 0.1], [0.2, 0.9]])
SQUARE = np.array([[0.0, 0.0], [0.8, 0.0], [0.1, 0.8], [0.9, 0.8]])


def cst(i1: int, i2: int, i3: int, E: float = 3.0, nu: float = 0.3, **rest: float) -> ForceSpec:
    return ForceSpec(type="elasticbodycstforce", i1=i1, i2=i2, i3=i3, youngsmodulus=E,
                     poissonratio=nu, **rest)


def filled(points: np.ndarray, spec: ForceSpec) -> ForceSpec:
    """``spec`` with rest coordinates defaulted to the points, as the reader does."""
    params = dict(spec.params)
    for k in (1, 2, 3):
        p = points[params[f"i{k}"]]
        params.setdefault(f"xb{k}x", float(p[0]))
        params.setdefault(f"xb{k}y", float(p[1]))
    return ForceSpec(type=spec.type, **params)


@pytest.fixture(params=["compiled", "numpy"])
def path(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Both ways of computing the derivatives: the compiled kernels and the numpy path."""
    if request.param == "numpy":
        monkeypatch.setenv("FOSSSIM_KERNELS", "numpy")
    else:
        monkeypatch.delenv("FOSSSIM_KERNELS", raising=False)
    return str(request.param)


@pytest.mark.parametrize("nu", [0.0, 0.3, -0.5, 0.49])
def test_derivatives_match_finite_differences(nu: float, path: str) -> None:
    spec = [filled(SQUARE, cst(0, 1, 2, nu=nu)), filled(SQUARE, cst(3, 2, 1, E=7.0, nu=nu))]
    s = system_with(SQUARE, spec)
    rng = np.random.default_rng(3)
    assert_derivatives(only_force(s), s.x0 + 0.15 * rng.standard_normal(8))


def test_derivatives_of_an_inverted_and_a_collapsed_triangle(path: str) -> None:
    s = system_with(TRI, [filled(TRI, cst(0, 1, 2))])
    inverted = np.array([[0.0, 0.0], [1.0, 0.1], [0.3, -0.8]]).ravel()
    collapsed = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.0]]).ravel()
    assert_derivatives(only_force(s), inverted)
    assert_derivatives(only_force(s), collapsed)


def test_energy_of_a_uniaxial_stretch() -> None:
    # rest: the unit right triangle; stretch x by s: eps_xx = s^2 - 1, the rest zero.
    rest = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    stretch = 1.2
    s = system_with(rest * [stretch, 1.0], [filled(rest, cst(0, 1, 2, E=10.0, nu=0.25))])
    exx = stretch**2 - 1
    expected = 10.0 * 0.5 / (2 * (1 - 0.25**2)) * exx**2
    assert only_force(s).energy(s.x0, s.v0) == pytest.approx(expected, rel=1e-14)


def test_rigid_motion_gives_no_force_and_no_energy(path: str) -> None:
    s = system_with(TRI, [filled(TRI, cst(0, 1, 2))])
    f = only_force(s)
    x = rigidly_moved(s.x0, 2.3, (-1.0, 5.0))
    np.testing.assert_allclose(gradient(f, x, s.v0), 0.0, atol=1e-13)
    assert f.energy(x, s.v0) == pytest.approx(0.0, abs=1e-26)


def test_rest_coordinates_may_differ_from_the_scene() -> None:
    # Course test00: the triangle sits at (2, 2) but its rest shape is at the origin.
    s = system_with(TRI + 2.0, [filled(TRI, cst(0, 1, 2))])
    np.testing.assert_allclose(gradient(only_force(s), s.x0, s.v0), 0.0, atol=1e-13)


def test_triangle_strain_signs() -> None:
    rest = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    s = system_with(rest, [filled(rest, cst(0, 1, 2))])
    tris, strain = triangle_strain(s, s.x0)
    np.testing.assert_array_equal(tris, [[0, 1, 2]])
    assert strain == pytest.approx([0.0], abs=1e-15)
    _, stretched = triangle_strain(s, (rest * [1.1, 1.0]).ravel())
    _, squeezed = triangle_strain(s, (rest * [1.0, 0.8]).ravel())
    _, rotated = triangle_strain(s, rigidly_moved((rest * [1.1, 1.0]).ravel(), 1.0, (2, 3)))
    assert stretched == pytest.approx([0.1], rel=1e-12)
    assert squeezed == pytest.approx([-0.2], rel=1e-12)
    assert rotated == pytest.approx([0.1], rel=1e-12)


def test_triangle_strain_without_cst_forces_is_empty() -> None:
    s = system_with(TRI, [])
    tris, strain = triangle_strain(s, s.x0)
    assert tris.shape == (0, 3) and strain.shape == (0,)
