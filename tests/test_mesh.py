"""fosssim.mesh: sheets and rods as scenes."""

import numpy as np
import pytest

from fosssim import mesh
from fosssim.forces.elastic_cst import triangle_strain
from fosssim.io.json import parse_scene_json, scene_to_json
from fosssim.io.xml import parse_scene, scene_to_xml
from fosssim.scene import SceneError
from fosssim.simulation import Simulation
from fosssim.system import System

NO_GRAVITY = mesh.Setup(gravity=0.0)
U_SHAPE = [(0, 0), (3, 0), (3, 2), (2, 2), (2, 1), (1, 1), (1, 2), (0, 2)]


def triangles(scene) -> np.ndarray:
    return np.array([[f.params[k] for k in ("i1", "i2", "i3")] for f in scene.forces
                     if f.type == "elasticbodycstforce"])


def positions(scene) -> np.ndarray:
    return np.array([(p.px, p.py) for p in scene.particles])


def areas(scene) -> np.ndarray:
    P, T = positions(scene), triangles(scene)
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def assert_at_rest(scene) -> None:
    s = System(scene)
    np.testing.assert_allclose(s.gradient(s.x0, s.v0), 0.0, atol=1e-12)


def test_rectangle_counts_areas_and_masses() -> None:
    sc = mesh.rectangle((2.0, 1.0), (8, 4), material=mesh.Material(density=3.0),
                        setup=NO_GRAVITY, fixed="left")
    assert len(sc.particles) == 9 * 5
    assert len(triangles(sc)) == 2 * 8 * 4
    A = areas(sc)
    assert np.all(A > 0)  # counterclockwise, no slivers
    assert A.sum() == pytest.approx(2.0)
    assert sum(p.m for p in sc.particles) == pytest.approx(3.0 * 2.0)
    fixed = [p for p in sc.particles if p.fixed]
    assert len(fixed) == 5 and all(p.px == -1.0 for p in fixed)
    assert len(sc.edges) == 2 * (8 + 4)  # boundary edges
    assert_at_rest(sc)


def test_rectangle_edge_modes() -> None:
    assert len(mesh.rectangle(cells=(3, 2), edges="all").edges) == 3 * 3 + 4 * 2 + 3 * 2
    assert mesh.rectangle(cells=(3, 2), edges="none").edges == []


def test_disc() -> None:
    sc = mesh.disc(0.5, 4, center=(1.0, 2.0), fixed="top", setup=NO_GRAVITY)
    assert len(sc.particles) == 1 + 3 * 4 * 5
    A = areas(sc)
    assert np.all(A > 0)
    # the inscribed 24-gon of the outer ring
    assert A.sum() == pytest.approx(0.5 * 24 * 0.25 * np.sin(2 * np.pi / 24))
    assert sum(p.fixed for p in sc.particles) == 1
    assert_at_rest(sc)


@pytest.mark.parametrize("corners, area", [(U_SHAPE, 5.0), (U_SHAPE[::-1], 5.0),
                                           ([(0, 0), (1, 0), (0.2, 0.3), (0, 1)], 0.25)])
def test_polygon_covers_exactly_its_inside(corners, area: float) -> None:
    sc = mesh.polygon(corners, 0.1, setup=NO_GRAVITY)
    A = areas(sc)
    assert np.all(A > 0)
    assert A.sum() == pytest.approx(area, rel=1e-9)
    assert_at_rest(sc)


@pytest.mark.parametrize("corners, message", [
    ([(0, 0), (1, 1), (1, 0), (0, 1)], "cross"),
    ([(0, 0), (1, 0)], "at least 3"),
    ([(0, 0), (1, 0), (2, 0)], "zero area"),
])
def test_bad_polygons(corners, message: str) -> None:
    with pytest.raises(SceneError, match=message):
        mesh.polygon(corners, 0.1)


def test_rod_forces_and_rest_shape() -> None:
    sc = mesh.rod([(0, 0), (1, 0), (1, 1)], segments=4, stretch=50.0, bend=2.0,
                  setup=NO_GRAVITY, fixed=[0])
    springs = [f.params for f in sc.forces if f.type == "elasticbodyspringforce"]
    hinges = [f.params for f in sc.forces if f.type == "elasticbodybendingforce"]
    assert len(sc.particles) == 5 and len(springs) == 4 and len(hinges) == 3
    assert [s["l0"] for s in springs] == pytest.approx([0.5] * 4)
    assert [h["theta0"] for h in hinges] == pytest.approx([0.0, np.pi / 2, 0.0])
    assert sc.particles[0].fixed and not sc.particles[1].fixed
    assert sum(p.m for p in sc.particles) == pytest.approx(2.0)
    assert_at_rest(sc)
    straight = mesh.rod([(0, 0), (1, 0), (1, 1)], straight=True, setup=NO_GRAVITY)
    assert [f.params["theta0"] for f in straight.forces
            if f.type == "elasticbodybendingforce"] == [0.0]


def test_rod_rejects_repeated_points() -> None:
    with pytest.raises(SceneError, match="same"):
        mesh.rod([(0, 0), (0, 0), (1, 0)])


def test_fixed_by_function_and_bad_choices() -> None:
    sc = mesh.rectangle(cells=(4, 2), fixed=lambda X: X[:, 0] + X[:, 1] > 1.2)
    assert [p.fixed for p in sc.particles] == [p.px + p.py > 1.2 for p in sc.particles]
    with pytest.raises(SceneError, match="unknown side 'middle'"):
        mesh.rectangle(fixed="middle")
    with pytest.raises(SceneError, match="does not exist"):
        mesh.rectangle(cells=(2, 2), fixed=[99])
    with pytest.raises(SceneError, match="Poisson"):
        mesh.rectangle(material=mesh.Material(poissonratio=1.0))
    with pytest.raises(SceneError, match="cell counts"):
        mesh.rectangle(cells=(0, 3))


def test_mesh_scenes_round_trip_through_xml_and_json() -> None:
    sc = mesh.disc(1.0, 3)
    assert parse_scene(scene_to_xml(sc)) == sc
    assert parse_scene_json(scene_to_json(sc)) == sc


def test_clamped_sheet_sags_stretched_on_top_compressed_below() -> None:
    # Euler-Bernoulli: near the clamp the top fibres stretch and the bottom ones shorten.
    sc = mesh.rectangle((2.0, 0.4), (10, 2), fixed="left",
                        setup=mesh.Setup(dt=0.02, duration=2.0))
    sim = Simulation(sc)
    for _ in range(100):
        sim.step()
    assert sim.x[1::2].min() < -0.3  # it sagged
    tris, strain = triangle_strain(sim.system, sim.x)
    P = positions(sc)
    centroid = P[tris].mean(axis=1)
    near_clamp = centroid[:, 0] < -0.6
    top = near_clamp & (centroid[:, 1] > 0.1)
    bottom = near_clamp & (centroid[:, 1] < -0.1)
    assert top.any() and bottom.any()
    assert np.all(strain[top] > 0.005) and np.all(strain[bottom] < -0.005)
