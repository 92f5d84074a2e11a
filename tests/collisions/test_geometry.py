"""Closest points, halfplane vectors, and degenerate geometry that must stay finite."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.collisions.geometry import halfplane_vectors, segment_closest
from fosssim.scene import Collision, Edge, Halfplane, Integrator, Particle, Scene
from fosssim.simulation import Simulation


def test_closest_points_clamp_to_the_segment() -> None:
    p = np.array([[0.5, 1.0], [-2.0, 0.0], [3.0, -1.0], [0.3, 0.0]])
    a = np.zeros((4, 2))
    b = np.tile([1.0, 0.0], (4, 1))
    alpha, c = segment_closest(p, a, b)
    assert np.allclose(alpha, [0.5, 0.0, 1.0, 0.3])
    assert np.allclose(c, [[0.5, 0], [0, 0], [1, 0], [0.3, 0]])


def test_a_zero_length_edge_has_alpha_zero() -> None:
    alpha, c = segment_closest(np.array([[1.0, 1.0]]), np.array([[2.0, 0.0]]),
                               np.array([[2.0, 0.0]]))
    assert alpha[0] == 0.0 and np.array_equal(c, [[2.0, 0.0]])


def test_halfplane_vectors_point_from_the_particle_to_the_line() -> None:
    p = np.array([[0.0, 3.0], [1.0, -1.0]])
    n = halfplane_vectors(p, np.zeros((2, 2)), np.array([[0.0, 2.0], [0.0, 2.0]]))
    assert np.allclose(n, [[0.0, -3.0], [0.0, 1.0]])
    unit = halfplane_vectors(p, np.zeros((2, 2)), np.array([[0.0, 1.0], [0.0, 1.0]]), unit=True)
    assert np.allclose(unit, n)


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("ctype", ["simple", "penalty", "continuous-time", "hybrid"])
@pytest.mark.parametrize("detection", ["allpairs", "contest"])
def test_degenerate_scenes_stay_finite(ctype: str, detection: str) -> None:
    """Coincident particles, a zero-length edge, a particle on a halfplane's line, no particles."""
    def scene(ps: list[Particle], edges: list[Edge]) -> Scene:
        return Scene(duration=0.05, integrator=Integrator(type="symplectic-euler", dt=0.01),
                     particles=ps, edges=edges,
                     halfplanes=[Halfplane(px=0, py=0, nx=0, ny=1)] if ps else [],
                     collision=Collision(type=ctype), collisiondetection=detection)

    assert len(list(Simulation(scene([], [])).frames())) == 6
    ps = [Particle(px=0, py=0, vx=1), Particle(px=0, py=0), Particle(px=0.5, py=0),
          Particle(px=0.5, py=0, vy=-1), Particle(px=0.05, py=0.05, vx=-1, fixed=True)]
    frames = list(Simulation(scene(ps, [Edge(i=2, j=3)])).frames())
    assert np.isfinite(frames[-1].x).all() and np.isfinite(frames[-1].v).all()
